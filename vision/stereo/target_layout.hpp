// The target layout (config/targets/*.yaml, documented in
// vision/stereo/README.md): which coded targets form the clusters {bb}, {aa},
// {ee} of §4 Step 3, how each cluster's frame is built, the targets' nominal
// positions, the target scheme, and the fixed transforms from the target
// frames to the kinematic frames {B}, {A}.
#pragma once

#include "kinematics/pose.hpp"
#include "vision/target_detection.hpp"

#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace stewart::vision {

/// Largest number of targets per cluster (fixed-size buffers on the real-time path).
inline constexpr int kMaxClusterTargets = 16;

/// One target cluster and its frame construction (§4 Step 3):
///  - origin: the centre of the circle fitted through the targets (origin_id < 0,
///    {bb} and {aa}) or a target ({ee}: target 37);
///  - x axis: toward target x_toward_id, projected into the fitted plane;
///  - z axis: normal to the plane fitted through the targets, pointing to the side
///    from which the targets, in the listed order, run counter-clockwise;
///  - y = z × x (right hand).
struct ClusterDef {
  std::string name;          ///< "bb", "aa", "ee"
  std::vector<int> ids;      ///< 3 … kMaxClusterTargets targets
  int origin_id = -1;        ///< < 0: centre of the fitted circle
  int x_toward_id = -1;
  /// Nominal coordinates of the targets in the cluster frame (mm), same order as
  /// ids (from the drawing; the survey replaces them with measured ones).
  std::vector<Eigen::Vector3d> nominal;

  int indexOf(int id) const;
};

struct TargetLayout {
  std::string name;
  TargetFamily family = TargetFamily::RingCodeSchneider;
  int bits = 14;             ///< ring-code segments N
  double dot_diameter_mm = 0;
  ClusterDef bb, aa, ee;
  /// Fixed transforms: pose of {bb} in {B} and of {aa} in {A} (identity by
  /// default): B_T_A = B_T_bb · bb_T_aa · (A_T_aa)⁻¹.
  Eigen::Isometry3d B_T_bb = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d A_T_aa = Eigen::Isometry3d::Identity();
};

/// Loads a layout; ConfigError "FILE:LINE: KEY: what — what to do" on errors
/// (unknown scheme, duplicate IDs, origin / x target not in the cluster, fewer
/// than 3 targets, collinear nominal targets, nominal frame inconsistent with
/// the construction rule).
TargetLayout loadTargetLayout(const std::string& path);
TargetLayout loadTargetLayoutString(const std::string& text, const std::string& name);

}  // namespace stewart::vision
