// The simulated cameras of [E1]: both images of the scene (sim/scene.hpp) for a
// platform pose, fast enough for 20 stereo pairs per second.
//
// What is modelled: perspective and the lens distortion of the calibration
// file (every point through vision::projectPoint), the coded targets of the
// base, the platform and the auxiliary tool on black backing discs (the [V1]
// renderer's area-averaged coverage model, with a fast atan2), a textured background (base plate,
// floor tiles, wall, boxes and bright screw heads as clutter, the tool's bar),
// the moving platform body (a textured plate with a darker rim) and the six
// legs, occlusion (a base target whose view is crossed by the plate or a leg,
// even partly, is not painted), defocus blur (Gaussian σ) and sensor noise
// (Gaussian σ, 8-bit quantisation).
//
// Optics before pixels for the coded targets (what the centres are measured
// on), as the [V2] test renderer (vision/stereo/render_view.hpp): each target's
// code ring and dot are painted optical_oversample × finer, blurred there and
// area-averaged onto the pixels, then added to the image whose rest (backing
// disc, background, plate, legs) is blurred as finished pixels. Blurring the
// target's finished pixels with the sampled σ 0.8 px kernel instead biases a
// dot's fitted centre by its sub-pixel phase (the kernel aliases: its spectrum
// is still 4 % at Nyquist; at 2 × it is 3e-6).
//
// How it is fast: everything static is rendered once per camera, blurred, and
// kept in 12.4 fixed point; per frame the visible base targets' blurred patches
// are pasted over it, and only the 64-px tiles touched by the platform body,
// legs and platform targets are refreshed, painted, blurred and written back
// (and not even those while the platform stands still). The noise comes from a
// pre-drawn Gaussian table (twice the image) read from a seeded random offset
// per frame.
#pragma once

#include "sim/scene.hpp"
#include "vision/targets/ring_code.hpp"

#include <opencv2/core.hpp>

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

namespace stewart::sim {

struct RenderOptions {
  double blur_sigma_px = 0.8;  ///< defocus (Gaussian σ, px)
  double noise_sigma = 2.0;    ///< sensor noise (grey levels)
  double ink = 230.0;          ///< target grey level (retro-reflective: light on dark)
  double backing = 22.0;       ///< grey level of the black disc behind each target
  double backing_radius_factor = 3.6;  ///< backing disc radius / dot radius
  int supersample = 8;         ///< sub-samples per axis at target edges
  int dot_supersample = 16;    ///< at the centre dot's edge (per pixel; per fine pixel: / optical_oversample)
  /// Targets blurred at this many sub-pixels per axis before pixel integration; 0: their finished pixels are
  /// blurred with the rest of the image.
  int optical_oversample = 2;
  bool occlusion = true;       ///< plate and legs hide base targets (and are drawn)
  bool clutter = true;         ///< boxes and bright screw heads in the background
  std::uint64_t seed = 1;      ///< background texture and noise table
  int threads = 1;             ///< 2: the right camera renders on a second thread (same images)
};

/// What one camera's image shows.
struct ViewInfo {
  std::vector<int> painted;  ///< target IDs painted
  std::vector<int> hidden;   ///< target IDs hidden by the plate or a leg
  std::vector<int> outside;  ///< target IDs (partly) outside the image or behind the camera
  cv::Rect dynamic;          ///< region repainted this frame
  double ms_static = 0, ms_paint = 0, ms_blur = 0, ms_noise = 0;  ///< time per stage
};

class CameraView;

/// Both cameras of a scene.
class StereoRenderer {
 public:
  StereoRenderer(const Scene& scene, const RenderOptions& opt = {});
  ~StereoRenderer();
  StereoRenderer(const StereoRenderer&) = delete;
  StereoRenderer& operator=(const StereoRenderer&) = delete;

  /// Renders the pair for the platform pose B_T_A (true pose). `frame` selects
  /// the noise (same scene, options, pose and frame ⇒ identical images).
  /// `left`/`right` are (re)used CV_8UC1 images of the calibrated size.
  /// `platform_present` false: the platform (plate, legs, its targets) is not in
  /// the images, as when it is removed to survey bb_T_ee (Eq. 15).
  void render(const Pose& platform, std::uint64_t frame, cv::Mat& left, cv::Mat& right, ViewInfo* left_info = nullptr,
              ViewInfo* right_info = nullptr, bool platform_present = true);

  const Scene& scene() const { return scene_; }

 private:
  Scene scene_;
  RenderOptions opt_;
  std::unique_ptr<vision::targets::RingCodebook> book_;
  std::array<std::unique_ptr<CameraView>, 2> views_;
};

/// Is the straight segment from `from` to `to` (in {B}) blocked by the
/// platform plate at `platform` or by one of the legs (true geometry)?
bool segmentBlocked(const Scene& scene, const Eigen::Isometry3d& B_T_A, const Eigen::Vector3d& from,
                    const Eigen::Vector3d& to);

}  // namespace stewart::sim
