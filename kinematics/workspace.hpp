// Workspace of the platform after Masory & Wang (paper ref. [31]): a pose is
// reachable when (1) every actuator is within its stroke, (2) every spherical
// joint is within its cone angle, and (3) no two legs interfere (the distance
// between their axes is at least one leg diameter).
#pragma once

#include "kinematics/inverse_kinematics.hpp"

#include <string>

namespace stewart {

enum WorkspaceViolation : unsigned {
  kWsOk = 0,
  kWsStroke = 1u << 0,
  kWsBaseJoint = 1u << 1,
  kWsPlatformJoint = 1u << 2,
  kWsLegInterference = 1u << 3,
  kWsInvalid = 1u << 4,
};

struct WorkspaceCheck {
  unsigned violations = kWsOk;  ///< bit set of WorkspaceViolation
  LegVector q = LegVector::Zero();
  double max_base_joint_angle = 0;      ///< rad
  double max_platform_joint_angle = 0;  ///< rad
  double min_leg_distance = 0;          ///< mm, between leg axes (segments)
  bool ok() const { return violations == kWsOk; }
};

/// Checks a pose against the geometry's limits (limits that are not set are
/// not checked). No allocation.
WorkspaceCheck checkWorkspace(const Geometry& g, const Pose& pose);

/// Human-readable reason for a failed check ("leg 3 stroke: q = 160.2 mm > 150 mm; …").
std::string describe(const Geometry& g, const WorkspaceCheck& c);

/// Shortest distance between segments [p0, p1] and [q0, q1].
double segmentDistance(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1);

}  // namespace stewart
