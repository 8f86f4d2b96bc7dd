// Inverse kinematics, Eq. 1: S_i·s_i = t + R·A_i − B_i.
#pragma once

#include "kinematics/geometry.hpp"

#include <string>

namespace stewart {

/// Leg vectors of one pose: everything Eq. 1 and the Jacobians need.
struct LegState {
  std::array<Vec3, kLegs> RA{};     ///< R·A_i expressed in {B}
  std::array<Vec3, kLegs> s{};      ///< unit leg vectors s_i (B_i → A_i)
  LegVector length = LegVector::Zero();  ///< leg lengths |t + R·A_i − B_i| (mm)
};

/// Fills `out` for `pose` (no allocation). Leg lengths of zero give s_i = 0.
void computeLegState(const Geometry& g, const Pose& pose, const Mat3& R, LegState& out);

struct IkResult {
  bool ok = false;
  LegVector length = LegVector::Zero();  ///< leg lengths S_i + q_i (mm)
  LegVector q = LegVector::Zero();       ///< actuator readings q_i = length − S_i (mm)
  std::string reason;
};

/// Eq. 1 solved for the legs: lengths and actuator readings of a pose.
/// Refuses non-finite poses. Does not check the workspace (see workspace.hpp).
IkResult inverseKinematics(const Geometry& g, const Pose& pose);

}  // namespace stewart
