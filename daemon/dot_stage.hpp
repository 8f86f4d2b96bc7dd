// DotStage: the stand-in measurement of the stand-in rig (daemon/dot_rig.hpp).
// Honest, bounded work on both full images:
//   1. full-frame search on a copy downsampled by coarse_factor (threshold,
//      4-connected blobs, at most max_blobs per image);
//   2. sub-pixel centre of every blob at full resolution (background-subtracted
//      intensity-weighted centroid);
//   3. identification: nearest projection of the dot layout at the predicted
//      pose (the last pose measured by this worker, else the platform's home),
//      gated by match_gate_px, one-to-one; repeated once from the fitted pose
//      when some targets were left unmatched (acquisition from a rough guess);
//   4. linear (DLT) triangulation of every dot seen by both cameras, in {bb};
//   5. rigid fit of the layout {aa} to them (rigid_fit.hpp) → bb_T_aa, Eq. 19
//      for (α, β, γ), covariance from the residuals.
// All buffers are allocated in the constructor.
#pragma once

#include "daemon/dot_rig.hpp"
#include "daemon/measurement_stage.hpp"

#include <vector>

namespace stewart::daemon {

class DotStage final : public MeasurementStage {
 public:
  DotStage(const DotStageConfig& cfg, const MeasurementConfig& m, const Pose& home, int width, int height);
  const char* name() const override { return "dots"; }
  void measure(const StereoInput& in, Measurement& out) override;

 private:
  struct Blob {
    Eigen::Vector2d centre;
    double mass;
    int id;
  };
  /// Steps 1–2 for one image; returns the number of blobs (≤ max_blobs).
  int findBlobs(const cv::Mat& img, int camera);
  /// Step 3 for one camera.
  void identify(int camera, const Pose& predicted);
  /// Step 4 for the identified targets: fills a_, b_, ids_ with n entries.
  void triangulateMatched(int& n, int& rejected);

  DotStageConfig cfg_;
  MeasurementConfig m_;
  DotRig rig_;
  Pose home_;
  Pose last_;
  bool have_last_ = false;
  cv::Mat small_;                 ///< downsampled image
  cv::Mat mask_;                  ///< CV_8UC1 visited flags of small_
  std::vector<int> stack_;        ///< flood-fill stack, size of small_
  std::array<std::vector<Blob>, 2> blobs_;
  std::array<int, 2> n_blobs_{};
  std::array<std::vector<int>, 2> blob_of_target_;  ///< per target: blob index or −1
  std::vector<Vec3> a_, b_;       ///< matched layout points and triangulated points
  std::vector<int> ids_;
};

}  // namespace stewart::daemon
