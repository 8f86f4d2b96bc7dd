// The paper's frame construction (§4 Step 3) from measured target positions:
// plane fit, circle fit, origin, x toward a target, z normal, y by the right
// hand. Used to define the frames and to survey the clusters; per frame the
// pose is then obtained by registration to the survey (cluster_registration.hpp).
#pragma once

#include "vision/stereo/target_layout.hpp"

#include <Eigen/Geometry>

namespace stewart::vision {

enum class FrameStatus : unsigned char {
  Ok = 0,
  TooFewTargets,   ///< fewer than 3 targets (or the origin / x target missing)
  Collinear,       ///< the targets do not span a plane
  OriginOnXTarget, ///< x target coincides with the origin
};
const char* toString(FrameStatus s);

struct PlaneFit {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< unit; sign by the listed order (counter-clockwise)
  double rms_mm = 0;        ///< distance of the points to the plane
  double planarity = 0;     ///< second / first singular value of the centred points (0: collinear)
};
/// Least-squares plane through n ≥ 3 points (SVD of the centred points); the
/// normal's sign makes the points, in their order, run counter-clockwise.
bool fitPlane(const Eigen::Vector3d* pts, int n, PlaneFit& out, double min_planarity = 1e-3);

/// Circle through n ≥ 3 coplanar points (algebraic least squares in the plane).
/// Returns the 3D centre and the radius.
bool fitCircle(const Eigen::Vector3d* pts, int n, const PlaneFit& plane, Eigen::Vector3d& centre, double& radius);

struct FrameResult {
  FrameStatus status = FrameStatus::Ok;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();  ///< pose of the cluster frame in the points' frame
  double circle_radius_mm = 0;
  bool ok() const { return status == FrameStatus::Ok; }
};

/// Builds the cluster frame from the positions of its targets, `pts[k]` for
/// def.ids[k]; `present[k]` false marks a target that was not measured. The
/// origin (circle or target) and the x target must be present.
FrameResult buildClusterFrame(const ClusterDef& def, const Eigen::Vector3d* pts, const bool* present);

}  // namespace stewart::vision
