// Forward kinematics: Newton–Raphson on Eq. 1 with the analytic Jacobian J_S.
//
// Unknown x = [t, α, β, γ]; residual f_i(x) = |t + R·A_i − B_i| − (S_i + q_i).
// ∂f/∂x = J_S (rows [s_iᵀ, (R·A_i × s_i)ᵀ·T_ω], Eq. 8–9), so each step solves
// J_S·Δx = −f. The step is solved in the dimensionless variables of §2
// ([t/r_a, θ], i.e. with J_Sr) so that the singularity test (reciprocal
// condition number of J_Sr) does not depend on the platform's size.
#pragma once

#include "kinematics/inverse_kinematics.hpp"

#include <Eigen/LU>

#include <string>

namespace stewart {

struct FkOptions {
  int max_iterations = 30;
  /// Converged when every |f_i| ≤ residual_tolerance (mm).
  double residual_tolerance = 1e-10;
  /// Near-singular when the reciprocal condition number of J_Sr is below this.
  double min_rcond = 1e-9;
  /// Give up when a step moves the platform further than this (mm or mm·rad/r_a).
  double max_step = 1e4;
};

enum class FkStatus { Converged, NotConverged, Singular, Diverged, InvalidInput };
const char* toString(FkStatus s);

struct FkResult {
  FkStatus status = FkStatus::InvalidInput;
  Pose pose;              ///< valid only when ok()
  int iterations = 0;     ///< Newton updates taken
  double residual = 0;    ///< max_i |f_i| at the returned pose (mm)
  double rcond = 0;       ///< reciprocal condition of J_Sr at the last linearisation
  std::string reason;     ///< why it failed (empty when converged)
  bool ok() const { return status == FkStatus::Converged; }
};

/// Per-call buffers (the "Data" of the Model/Data split). Reusable; no
/// allocation happens inside forwardKinematics().
struct FkWorkspace {
  LegState legs;
  Mat6 J;
  Vec6 f;
  Eigen::PartialPivLU<Mat6> lu;
};

/// Solves Eq. 1 for the pose given actuator readings q (mm) from `seed`
/// (home or the previous solution). Never returns a wrong pose silently:
/// status says Converged only when the residual met the tolerance.
FkResult forwardKinematics(const Geometry& g, const LegVector& q, const Pose& seed,
                           FkWorkspace& ws, const FkOptions& opt = {});

/// Convenience overload with its own workspace.
FkResult forwardKinematics(const Geometry& g, const LegVector& q, const Pose& seed,
                           const FkOptions& opt = {});

}  // namespace stewart
