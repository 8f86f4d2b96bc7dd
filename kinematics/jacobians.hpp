// Jacobians of the closed loop (Eq. 8–12).
//
// Differentiating Eq. 2 and multiplying by s_riᵀ (Eq. 6–8) gives per leg
//   [s_riᵀ  (R·A_ri × s_ri)ᵀ·T_ω]·[δt_r; δθ] = [s_riᵀ  −s_riᵀ·R  1]·[δB_ri; δA_ri; δS_ri]   (Eq. 9)
// and for the six legs δX_r = J_Sr⁻¹·J_Pr·δζ_r (Eq. 12), with r-subscripted
// lengths divided by r_a (Eq. 2) and δζ = δζ_r·r_a (Eq. 14).
//
// The dimensional form (r_a = 1, lengths in mm, angles in rad) is the same
// expression; J_S is also the FK Jacobian ∂L/∂[t, α, β, γ].
#pragma once

#include "kinematics/inverse_kinematics.hpp"

#include <Eigen/LU>

namespace stewart {

/// J_S (dimensional) from a leg state: row i = [s_iᵀ, (R·A_i × s_i)ᵀ·T_ω].
/// Its rows are ∂(leg length i)/∂[t, α, β, γ].
void jacobianS(const LegState& st, const Mat3& T_omega, Mat6& J_S);

/// J_Sr of Eq. 12 at scale r_a: row i = [s_riᵀ, (R·A_ri × s_ri)ᵀ·T_ω] with A_ri = A_i/r_a.
/// (s_ri = s_i: dividing Eq. 1 by r_a does not change the leg directions.)
void jacobianSr(const LegState& st, const Mat3& T_omega, double r_a, Mat6& J_Sr);

/// J_Pr of Eq. 12 (the same matrix in the dimensional model): row i holds
/// [s_riᵀ, −s_riᵀ·R, 1] in columns 7i … 7i+6 (Eq. 11 order), zeros elsewhere.
void jacobianPr(const LegState& st, const Mat3& R, Mat6x42& J_Pr);

/// The pieces of Eq. 12 at a pose: R, the leg state and the LU of J_Sr at scale r_a.
/// Returns false when J_Sr is singular (reciprocal condition below `min_rcond`).
struct PoseLinearisation {
  Mat3 R;
  LegState st;
  Eigen::PartialPivLU<Mat6> lu;
  double rcond = 0;
};
bool linearise(const Geometry& g, const Pose& pose, double r_a, PoseLinearisation& out, double min_rcond = 1e-12);

/// The error model of one pose, G = J_Sr⁻¹·J_Pr (Eq. 12). With r_a = 1 it is
/// the dimensional model δX = J_S⁻¹·J_P·δζ (mm, rad). Returns false when J_Sr
/// is singular (reciprocal condition below `min_rcond`).
bool errorModel(const Geometry& g, const Pose& pose, double r_a, Mat6x42& G,
                double min_rcond = 1e-12, double* rcond_out = nullptr);

}  // namespace stewart
