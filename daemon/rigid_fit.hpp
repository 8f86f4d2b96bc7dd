// Rigid transform between corresponding point sets (Kabsch / Horn, SVD of the
// cross-covariance) and its covariance from the fit residuals: the step from
// triangulated targets to bb_T_aa (Eq. 16–17) of the stand-in stage.
#pragma once

#include "kinematics/pose.hpp"

#include <array>

namespace stewart::daemon {

struct RigidFitResult {
  bool ok = false;
  Eigen::Isometry3d bb_T_aa = Eigen::Isometry3d::Identity();
  double rms_mm = 0;
  Mat6 covariance = Mat6::Zero();  ///< of (x, y, z, α, β, γ), see rigidFit()
};

/// Finds T minimising Σ |b_i − T·a_i|² over n pairs (n ≥ 3, not collinear).
/// Covariance: σ²·(JᵀJ)⁻¹ with J_i = [I, −[R·a_i]×·T_ω] (Eq. 5 maps Euler rates
/// to ω) and σ² = max(Σ r² / (3n − 6), min_sigma²).
RigidFitResult rigidFit(const Vec3* a, const Vec3* b, int n, double min_sigma_mm);

}  // namespace stewart::daemon
