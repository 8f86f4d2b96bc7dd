// The coded-target measurement stage: the [V1] ring-target detector on both
// images, then the [V2] chain (triangulation → clusters {bb}, {aa}, {ee} →
// bb_T_aa, Eq. 16 → B_T_A, Eq. 17–19, with covariance). bb_T_ee (Eq. 15) comes
// from a file, or is measured by the stage itself from the first frames in
// which {bb} and {ee} are both seen (and then written to the session, so that
// --resume reads it back); meanwhile the pose is measured through {bb} directly.
#pragma once

#include "daemon/measurement_stage.hpp"
#include "vision/stereo/pose_measurement.hpp"
#include "vision/targets/detector.hpp"
#include "vision/targets/tracker.hpp"

#include <condition_variable>
#include <exception>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

namespace stewart::daemon {

struct CodedTargetStageConfig {
  std::optional<std::string> bb_T_ee_path;  ///< file written by `stewart survey`; else measured online
  std::optional<std::string> bb_T_ee_save_path;  ///< measured online: kept here (the session's bb_T_ee.yaml)
  int bb_T_ee_frames = 20;                  ///< frames averaged when measured online
  vision::targets::Polarity polarity = vision::targets::Polarity::Light;
  int reference_window = 1;                 ///< PoseMeasurementModel::reference_window
  double threshold_offset = 0;              ///< DetectorOptions::threshold_offset (0: automatic)
  double min_dot_diameter_px = 0;           ///< DetectorOptions::min_dot_diameter_px (0: its default)
  bool parallel_cameras = true;             ///< detect the right image on a second thread of the stage
  /// [V3] tracking (rig.yaml measurement.coded_targets.tracking): 0 = a full detection of every image;
  /// K ≥ 1 = ViSP's vpDot2 follows the targets, a full detection every K-th pair and at once on a loss.
  int tracking_redetect_every = 0;
};

class CodedTargetStage : public MeasurementStage {
 public:
  CodedTargetStage(const vision::StereoRig& rig, const vision::TargetLayout& layout,
                   const CodedTargetStageConfig& cfg);
  ~CodedTargetStage() override;
  const char* name() const override { return "coded_targets"; }
  void measure(const StereoInput& in, Measurement& out) override;
  bool haveBbTee() const { return model_.bb_T_ee.ok; }
  /// Each pair on its own once bb_T_ee is known (and no reference averaging, no tracking).
  bool stateful() const override {
    return !model_.bb_T_ee.ok || cfg_.reference_window > 1 || cfg_.tracking_redetect_every > 0;
  }

 private:
  vision::PoseMeasurementModel model_;
  vision::PoseMeasurementData data_;
  vision::targets::RingTargetDetector left_, right_;
  std::unique_ptr<vision::targets::TargetTracker> left_track_, right_track_;  ///< tracking only
  CodedTargetStageConfig cfg_;
  /// One camera's targets (0 left, 1 right) into `out`, its withheld / tracking counts into `counts`.
  void detect(int camera, const cv::Mat& image, vision::Detections& out, DetectionCounts& counts);
  std::vector<std::vector<vision::TriangulatedPoint>> warmup_;  ///< frames for bb_T_ee (start-up only)

  // The right camera's detection thread (parallel_cameras): one job at a time.
  void rightLoop();
  std::thread right_thread_;
  std::mutex right_mutex_;
  std::condition_variable right_cv_;
  const cv::Mat* right_image_ = nullptr;
  vision::Detections* right_out_ = nullptr;
  DetectionCounts right_counts_;
  bool right_job_ = false, right_done_ = false, right_stop_ = false;
  std::exception_ptr right_error_;  ///< what the right camera's detection threw (rethrown by measure)
};

}  // namespace stewart::daemon
