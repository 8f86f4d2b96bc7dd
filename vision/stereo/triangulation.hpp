// Triangulation of the targets seen by both cameras (§4: "the spatial position
// of coding targets"): undistortion, linear (DLT) triangulation, then a
// Gauss–Newton refinement that minimises the covariance-weighted reprojection
// error in both images; per point a 3×3 covariance (from the centre
// covariances and the ray geometry, (JᵀWJ)⁻¹) and the reprojection residuals.
// Points are in the left camera's frame (mm). No allocation once `out` has
// reserved capacity (real-time path).
#pragma once

#include "vision/stereo/camera_model.hpp"
#include "vision/target_detection.hpp"

#include <Eigen/Core>

#include <vector>

namespace stewart::vision {

enum class PointStatus : unsigned char {
  Ok = 0,
  LeftOnly,            ///< seen by the left camera only
  RightOnly,           ///< seen by the right camera only
  DuplicateId,         ///< the ID appears more than once in one image
  OutsideModel,        ///< undistortion did not converge (far outside the calibrated field)
  BehindCamera,        ///< the triangulated point is not in front of both cameras
  ResidualTooLarge,    ///< reprojection residual above the threshold: a mismatch or a bad centre
};
const char* toString(PointStatus s);

struct TriangulatedPoint {
  int id = -1;
  PointStatus status = PointStatus::Ok;
  Eigen::Vector3d X = Eigen::Vector3d::Zero();  ///< left camera frame (mm)
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  ///< mm²
  Vec2 left_px = Vec2::Zero(), right_px = Vec2::Zero();  ///< detected centres
  Vec2 residual_left = Vec2::Zero(), residual_right = Vec2::Zero();  ///< projected − detected (px)
  bool ok() const { return status == PointStatus::Ok; }
};

struct TriangulationOptions {
  /// A point is rejected when the reprojection residual in either image
  /// exceeds this (px). Well-detected targets stay below 0.1 px.
  double max_residual_px = 1.0;
  int max_iterations = 10;
  /// triangulateTargets (eccentricity.hpp): move circular targets' detections from
  /// their ellipse centre to the image of the circle's centre, from the cluster's plane.
  bool correct_eccentricity = true;
};

/// Triangulates every ID of `left`/`right`. `out` receives one entry per ID
/// (ok or with the reason), in the order of `left` then right-only IDs.
void triangulate(const StereoRig& rig, const Detections& left, const Detections& right,
                 const TriangulationOptions& o, std::vector<TriangulatedPoint>& out);

/// One point from two pixel observations with covariances (px²).
TriangulatedPoint triangulatePoint(const StereoRig& rig, const Vec2& left_px, const Mat2& left_cov,
                                   const Vec2& right_px, const Mat2& right_cov, const TriangulationOptions& o = {});

}  // namespace stewart::vision
