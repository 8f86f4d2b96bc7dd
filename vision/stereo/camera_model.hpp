// Pinhole camera with OpenCV's distortion model, the calibrated stereo pair,
// and their files (OpenCV YAML via cv::FileStorage).
//
// Distortion (OpenCV): with x, y the normalised pinhole coordinates and
// r² = x² + y²,
//   x_d = x·(1 + k1 r² + k2 r⁴ + k3 r⁶)/(1 + k4 r² + k5 r⁴ + k6 r⁶) + 2 p1 x y + p2 (r² + 2x²)
//   y_d = y·(…same ratio…)                                           + p1 (r² + 2y²) + 2 p2 x y
//   u = fx x_d + cx,  v = fy y_d + cy      (pixels, OpenCV convention).
// D holds (k1, k2, p1, p2, k3, k4, k5, k6); fewer coefficients mean zeros.
#pragma once

#include <Eigen/Core>

#include <array>
#include <string>

namespace stewart::vision {

using Vec2 = Eigen::Vector2d;
using Mat2 = Eigen::Matrix2d;

struct CameraIntrinsics {
  double fx = 1, fy = 1, cx = 0, cy = 0;
  std::array<double, 8> D{};  ///< k1, k2, p1, p2, k3, k4, k5, k6
  int width = 0, height = 0;  ///< image size (px)

  Eigen::Matrix3d K() const;
  bool rational() const { return D[5] != 0 || D[6] != 0 || D[7] != 0; }
};

/// Normalised undistorted (x, y) → normalised distorted; optional 2×2 Jacobian.
Vec2 distortNormalised(const CameraIntrinsics& c, const Vec2& xy, Mat2* J = nullptr);
/// Normalised undistorted → pixel; optional Jacobian d(pixel)/d(xy).
Vec2 normalisedToPixel(const CameraIntrinsics& c, const Vec2& xy, Mat2* J = nullptr);
/// Pixel → normalised undistorted coordinates by Newton iteration on the
/// distortion model (no allocation). Returns false when it did not converge
/// (points far outside the calibrated field).
bool pixelToNormalised(const CameraIntrinsics& c, const Vec2& px, Vec2& xy);
/// Projects a point given in this camera's frame (mm, z forward); optional
/// Jacobian d(pixel)/d(X). Requires X.z() > 0.
Vec2 projectPoint(const CameraIntrinsics& c, const Eigen::Vector3d& X, Eigen::Matrix<double, 2, 3>* J = nullptr);

/// Empty when an image of width × height fits the calibration of `c` (or `c`
/// has no recorded size); otherwise what differs and what to do.
std::string checkImageSize(const CameraIntrinsics& c, int width, int height, const char* which);

/// Calibrated stereo pair. The measurement frame is the left camera's:
/// X_right = R·X_left + T (OpenCV's stereoCalibrate convention, T in mm).
struct StereoRig {
  CameraIntrinsics left, right;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d T = Eigen::Vector3d::Zero();
  /// Optional calibration quality as stored in the file (px; < 0 unknown).
  double rms_px = -1, epipolar_px = -1;

  double baseline() const { return T.norm(); }
  Eigen::Matrix3d essential() const;    ///< E = [T]× R
  Eigen::Matrix3d fundamental() const;  ///< F = K_r⁻ᵀ E K_l⁻¹
};

/// Reads a stereo file written by writeStereoRig, or the pair of files of
/// OpenCV's stereo_calib sample: pass "intrinsics.yml" (M1, D1, M2, D2) and
/// "extrinsics.yml" (R, T) as `path` and `extrinsics_path`. Image sizes are
/// taken from image_width/image_height (or the sample's absence of them: 0).
/// Throws ConfigError "FILE:LINE: KEY: what — what to do" on malformed files.
StereoRig readStereoRig(const std::string& path, const std::string& extrinsics_path = "");

/// Text of the stereo file (OpenCV YAML): per camera K, D, image size; R, T
/// (left → right), E, F and the rectification R1, R2, P1, P2, Q from
/// cv::stereoRectify. Written atomically by the caller.
std::string stereoRigToYaml(const StereoRig& rig);
/// Writes atomically; returns an empty string or the reason.
std::string writeStereoRig(const std::string& path, const StereoRig& rig);

}  // namespace stewart::vision
