// Basic fixed-size types shared by the kinematics library.
// Units everywhere: millimetres, radians (DESIGN.md, Conventions).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>

namespace stewart {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

/// Number of legs of a 6-6 Stewart platform.
inline constexpr int kLegs = 6;
/// Parameters per leg in the error model: δB_i (3), δA_i (3), δS_i (1) — Eq. 11.
inline constexpr int kParamsPerLeg = 7;
/// Total geometric parameters δζ = [δB_i, δA_i, δS_i], i = 1…6 — Eq. 11.
inline constexpr int kParams = kLegs * kParamsPerLeg;

using Vec42 = Eigen::Matrix<double, kParams, 1>;
using Mat6x42 = Eigen::Matrix<double, 6, kParams>;

/// Actuator readings q_i (mm); leg length = S_i + q_i.
using LegVector = Vec6;

}  // namespace stewart
