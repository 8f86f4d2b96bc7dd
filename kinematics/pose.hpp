// Pose of the moving platform {A} in the base frame {B} and the paper's Euler
// convention: R = Rz(γ)·Ry(β)·Rx(α) (Eq. 17), extraction per Eq. 19, and the
// map from Euler rates to angular velocity ω = T_ω·[α̇ β̇ γ̇]ᵀ (Eq. 5).
#pragma once

#include "kinematics/types.hpp"

#include <string>

namespace stewart {

/// 6-DOF pose: position t (mm) and Euler angles (α, β, γ) (rad), always in
/// that order. The rotation is R = Rz(γ)·Ry(β)·Rx(α) (Eq. 17).
struct Pose {
  Vec3 t = Vec3::Zero();
  Vec3 angles = Vec3::Zero();  // (α, β, γ)

  static Pose fromVector(const Vec6& x) { return Pose{x.head<3>(), x.tail<3>()}; }
  Vec6 vector() const {
    Vec6 x;
    x << t, angles;
    return x;
  }
  bool allFinite() const { return t.allFinite() && angles.allFinite(); }
};

/// R = Rz(γ)·Ry(β)·Rx(α), written out element by element as Eq. 17
/// (the paper's T_13 term "sφ·sα" is a typo for sγ·sα).
Mat3 rotationFromEuler(const Vec3& angles);

/// T_ω of Eq. 5: ω = T_ω·[α̇ β̇ γ̇]ᵀ for R = Rz(γ)Ry(β)Rx(α).
Mat3 eulerRateToOmega(const Vec3& angles);

/// Homogeneous transform of a pose (X_T_Y as a 4×4 matrix, Eq. 17).
Eigen::Isometry3d toIsometry(const Pose& pose);

/// Result of Eq. 19: (α, β, γ) from a rotation matrix, or a reason why not.
struct EulerResult {
  bool ok = false;
  Vec3 angles = Vec3::Zero();
  std::string reason;
};

/// Default limit on |cos β| below which Eq. 19 is refused (β within ≈ 0.06°
/// of ±90°, where α and γ are no longer separable: gimbal lock).
inline constexpr double kGimbalCosLimit = 1e-3;

/// Eq. 19: β = asin(−T31), α = atan2(T32/cβ, T33/cβ), γ = atan2(T21/cβ, T11/cβ).
/// β is computed as atan2(−T31, √(T11² + T21²)), which is the same angle as
/// asin(−T31) on β ∈ [−90°, 90°] but keeps full precision near the limits.
/// Refuses (ok = false, with the reason) when |cos β| < cos_limit.
EulerResult eulerFromRotation(const Mat3& R, double cos_limit = kGimbalCosLimit);

/// Pose from a homogeneous transform (Eq. 18–19).
EulerResult poseFromIsometry(const Eigen::Isometry3d& T, Pose& out,
                             double cos_limit = kGimbalCosLimit);

/// Wrap an angle to (−π, π].
double wrapAngle(double a);

/// Pose difference δX = a − b: δt in mm and δθ = Euler-angle differences,
/// each wrapped to (−π, π] (the δX of Eq. 10 before scaling).
Vec6 poseDifference(const Pose& a, const Pose& b);

double deg2rad(double deg);
double rad2deg(double rad);

}  // namespace stewart
