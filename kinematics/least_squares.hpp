// Linear least squares through the SVD, with the diagnostics the paper's §3
// discussion needs (singular values, numerical rank, condition number).
//
// A (m×n, m ≥ n) is first reduced by Householder QR, A = Q·R; the SVD of the
// small n×n factor R = U_R·Σ·Vᵀ gives the SVD of A (same Σ and V), so the
// cost is one QR of A plus an n×n SVD.
#pragma once

#include <Eigen/Core>

namespace stewart {

struct SvdSolve {
  Eigen::VectorXd x;               ///< minimum-norm least-squares solution
  Eigen::VectorXd singular_values; ///< descending
  Eigen::MatrixXd V;               ///< right singular vectors (n×n)
  int rank = 0;                    ///< singular values above rcond·σ_max
  double condition_number = 0;     ///< σ_max / σ_min (inf when σ_min = 0)
};

/// Solves min |A·x − b|₂; singular values below rcond·σ_max are treated as
/// zero (truncated SVD) and reduce the rank.
void solveLeastSquares(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, double rcond, SvdSolve& out);
/// The same, with the QR computed in A's own storage (A is overwritten): no m×n copy, the very
/// same arithmetic (for a caller that no longer needs A, e.g. a 6·10⁶ × 42 stacked model).
void solveLeastSquaresInPlace(Eigen::MatrixXd& A, const Eigen::VectorXd& b, double rcond, SvdSolve& out);

/// Condition number σ_max/σ_min of A (m ≥ n).
double conditionNumber(const Eigen::MatrixXd& A);

}  // namespace stewart
