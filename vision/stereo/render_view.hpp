// Rendering ring-coded targets into one camera's image through the full
// camera model of this folder (pinhole + OpenCV distortion): the source of
// realistic rig images for the [V2] accuracy tests and the [E1] simulator.
//
// Each target lives on its own plane (z = 0 of its frame, printed side seen
// from −z, as targets::homographyFromPose expects). Its image is painted with
// the [V1] renderer through homographies fitted to the distorted projections
// of a grid of points on the target: one over the code ring, one over the dot
// alone (over ±3.2 r the distortion's non-projective part misplaces the dot's
// edge by ~0.002 px, over ±r by 0.0003 px).
//
// Optics before pixels: with `blur_sigma_px` set, each target is painted into
// its own patch at `optical_oversample` × the resolution, blurred there and
// area-averaged onto the pixels (a lens blurs the continuous image, the pixel
// integrates the result). Blurring the finished pixels instead with a sampled
// σ 0.8 px kernel (finishImage) moves a dot's fitted centre by ~0.0017 px RMS,
// depending on its sub-pixel phase, and the rig's accuracy figures then show the
// renderer, not the measurement.
#pragma once

#include "vision/stereo/camera_model.hpp"
#include "vision/targets/renderer.hpp"

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <vector>

namespace stewart::vision {

/// One target in a camera's frame.
struct PlacedTarget {
  int id = 0;
  Eigen::Isometry3d cam_T_target = Eigen::Isometry3d::Identity();
};

struct ViewRenderOptions {
  double ground = 30.0;  ///< background grey level
  double ink = 230.0;    ///< target grey level (light targets on a dark ground)
  int supersample = 8;
  /// The dots (what the centres are measured on) more finely: point samples leave a
  /// per-pixel coverage error that shows as a fixed ~0.003 px centre error at 8.
  int dot_supersample = 32;
  /// > 0: blur (Gaussian σ, px) applied per target at optical_oversample × the
  /// resolution before pixel integration; finish the canvas then without blur.
  double blur_sigma_px = 0;
  int optical_oversample = 3;
};

/// What was painted: per target the true image of its centre, or why not.
struct RenderedTarget {
  int id = 0;
  bool painted = false;
  Vec2 centre = Vec2::Zero();  ///< projection of the target's centre (distorted, px)
};

/// Local homography of a target plane through the camera model; false when a
/// part of the target is behind the camera or outside the image.
bool targetHomography(const CameraIntrinsics& cam, const Eigen::Isometry3d& cam_T_target, double extent_mm,
                      Eigen::Matrix3d& H);

/// Pixel x of a canvas ↔ pixel s·(x − x0) + (s − 1)/2 of a patch that starts at (x0, y0) and is s times finer
/// (translation, then scale about pixel centres): the homography of a canvas-plane map into the patch is
/// canvasToPatch · H.
Eigen::Matrix3d canvasToPatch(int x0, int y0, int s);

/// Flips a target frame (180° about its x axis) when its printed side would
/// face away from the camera, so the camera always sees the front.
Eigen::Isometry3d facingCamera(const Eigen::Isometry3d& cam_T_target);

/// Paints the targets into a float canvas (see targets::makeCanvas) of the
/// camera's size, filled with opt.ground; finish with targets::finishImage
/// (blur unless opt.blur_sigma_px, noise, 8 bits). Targets must not overlap.
void paintView(cv::Mat& canvas, const CameraIntrinsics& cam, const targets::RingCodebook& book, double dot_radius_mm,
               const std::vector<PlacedTarget>& targets, const ViewRenderOptions& opt,
               std::vector<RenderedTarget>* painted = nullptr);

}  // namespace stewart::vision
