// Rendering ring-coded targets into grey images: the test, simulation and
// printing source of target images ([V1] tests, [V2] stereo rigs, [E1] simulator).
//
// A target lives on a plane with its own 2-D coordinates (mm; origin at the
// dot centre, x and y as printed, y "down" like the image). It is placed in an
// image by a homography H that maps target-plane points (x, y, 1) to image
// pixels (OpenCV convention: integer coordinates at pixel centres). Use
// homographyFromPose() for a pinhole camera, or any H (e.g. a scale and a
// translation for a printed sheet).
//
// Each pixel's value is the exact area average of the target over the pixel
// (supersampled s×s where an edge crosses it; interior pixels are evaluated
// once), composited over what the canvas holds; then finishImage() applies an
// optional Gaussian blur (optics) and Gaussian noise (sensor) and quantises to 8 bits.
//
//   cv::Mat canvas = makeCanvas({640, 480}, 30.0);          // dark ground
//   RingCodebook book(14, RingScheme::Schneider);
//   paintRingTarget(canvas, ringTarget(book, 17, 2.0), homographyFromPose(K, c_T_t), 230.0);
//   cv::Mat img = finishImage(canvas, {0.8 /*blur px*/, 2.0 /*noise grey*/, 42 /*seed*/});
//
// or in one call: renderScene(size, {{ringTarget(book, 17, 2.0), H}, …}, defaultShade(Polarity::Light), {0.8, 2.0, 42});
#pragma once

#include "vision/targets/ring_code.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

namespace stewart::vision::targets {

/// One ring-coded target in its plane.
struct RingTarget {
  int bits = 14;               ///< N segments
  std::uint32_t segments = 0;  ///< bit k set = segment k filled
  double dot_radius = 1.0;     ///< r, in plane units (mm)
};

/// The target of an ID of a codebook (precondition: the ID exists).
RingTarget ringTarget(const RingCodebook& book, int id, double dot_radius);

/// H = K·[r1 r2 t] for a target plane at pose camera_T_target (plane z = 0).
Eigen::Matrix3d homographyFromPose(const Eigen::Matrix3d& K, const Eigen::Isometry3d& camera_T_target);

/// Image of a target-plane point through H.
Eigen::Vector2d applyHomography(const Eigen::Matrix3d& H, const Eigen::Vector2d& p);

/// The true projected dot centre, H·(0, 0, 1).
inline Eigen::Vector2d projectedCentre(const Eigen::Matrix3d& H) { return applyHomography(H, {0.0, 0.0}); }

/// A float canvas (CV_32FC1) filled with the ground grey level.
cv::Mat makeCanvas(cv::Size size, double ground);

/// Composites the target (dot and filled segments in grey level `ink`) over
/// the canvas: pixel = pixel·(1 − coverage) + ink·coverage. `supersample` ≥ 1
/// sub-samples per axis at edge pixels. The target must lie in front of the
/// camera (H must not map any of it through the line at infinity).
void paintRingTarget(cv::Mat& canvas, const RingTarget& target, const Eigen::Matrix3d& H, double ink,
                     int supersample = 8);

/// The code ring alone (2r … 3r), for a renderer that paints the dot with its own,
/// more local homography (vision/stereo/render_view: distortion across the ring).
void paintCodeRing(cv::Mat& canvas, const RingTarget& target, const Eigen::Matrix3d& H, double ink,
                   int supersample = 8);

/// Same compositing for a filled disc of radius `radius` (plain dots).
void paintDisc(cv::Mat& canvas, double radius, const Eigen::Matrix3d& H, double ink, int supersample = 8);

/// Grey levels of a target of a polarity.
struct Shade {
  double ground, ink;
};
/// Light: ground 30, ink 220; Dark: ground 220, ink 30 (Auto is treated as Light).
Shade defaultShade(Polarity polarity);

struct FinishOptions {
  double blur_sigma_px = 0;  ///< Gaussian blur σ (px); 0 = none
  double noise_sigma = 0;    ///< additive Gaussian noise σ (grey levels); 0 = none
  std::uint64_t seed = 1;    ///< noise seed
};

/// Blur, noise, rounding and saturation to CV_8UC1.
cv::Mat finishImage(const cv::Mat& canvas, const FinishOptions& options);

/// One target of a scene and its plane → image homography.
struct SceneTarget {
  RingTarget target;
  Eigen::Matrix3d H = Eigen::Matrix3d::Identity();
};

/// The one-call form: ground, all targets (ink of the shade), blur and noise.
cv::Mat renderScene(cv::Size size, const std::vector<SceneTarget>& targets, const Shade& shade,
                    const FinishOptions& options, int supersample = 8);

}  // namespace stewart::vision::targets
