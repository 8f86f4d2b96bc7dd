// The stand-in stereo rig of the "dots" measurement stage: two pinhole cameras
// with known poses in {bb} and round dots of known positions in {aa}. The same
// model renders synthetic pairs (tests, benchmark, integration publisher) and
// is what DotStage inverts, so both sides share one definition (config/rig.yaml).
#pragma once

#include "daemon/config.hpp"
#include "kinematics/pose.hpp"

#include <opencv2/core.hpp>

#include <array>
#include <cstdint>
#include <vector>

namespace stewart::daemon {

/// P = K·[R | t] of one camera: maps a point of {bb} (mm) to pixels.
struct PinholeCamera {
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  Eigen::Isometry3d cam_T_bb = Eigen::Isometry3d::Identity();  ///< {bb} expressed in the camera frame
  Eigen::Matrix<double, 3, 4> P = Eigen::Matrix<double, 3, 4>::Zero();
  /// Pixel of a point of {bb}; false when it is behind the camera.
  bool project(const Vec3& p_bb, Eigen::Vector2d& px) const;
};

PinholeCamera makeCamera(const DotCamera& c);

struct DotRig {
  std::array<PinholeCamera, 2> camera;
  std::vector<Vec3> targets_aa;  ///< dot centres in {aa}; id = index + 1
  double dot_radius_mm = 6;
};

DotRig makeDotRig(const DotStageConfig& c);

/// Renders what a camera sees of the dots at platform pose bb_T_aa: bright dots
/// (grey 230) on a textured dark background (≈ 40, seeded noise of σ ≈ 4 made
/// once in `background`). Each pixel's coverage by the exactly projected disc
/// (the plane's homography, 4 × 4 samples per pixel) sets its grey level, so the
/// rendering has no sub-pixel bias (OpenCV's anti-aliased fillPoly has up to
/// 0.06 px). `out` is CV_8UC1 of the background's size.
void renderDots(const DotRig& rig, int camera, const Pose& bb_T_aa, const cv::Mat& background, cv::Mat& out);

/// Seeded static background texture (CV_8UC1).
cv::Mat makeBackground(int width, int height, std::uint64_t seed);

}  // namespace stewart::daemon
