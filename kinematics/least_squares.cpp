#include "kinematics/least_squares.hpp"

#include <Eigen/QR>
#include <Eigen/SVD>

#include <limits>

namespace stewart {

namespace {

// The SVD of the n×n factor R (A = Q·R). JacobiSVD, not BDCSVD: measured here, 1.0 / 2.1 ms for n = 42 / 54
// against BDCSVD's 0.5 / 0.9 ms (a few calls per identification: +0.5 ms of 4 ms), Jacobi is the more accurate
// of the two (small singular values to high relative accuracy), and BDCSVD<MatrixXd> alone cost 64 s of
// compiler time in the sanitizer build (CI time, [R1]).
using Svd = Eigen::JacobiSVD<Eigen::MatrixXd>;

/// Householder QR of A in its own storage; returns R (n×n) and, when b is given, the first n entries of Qᵀ·b.
Eigen::MatrixXd reduceToR(Eigen::Ref<Eigen::MatrixXd> A, const Eigen::VectorXd* b, Eigen::VectorXd* qtb) {
  const Eigen::Index n = A.cols();
  const Eigen::HouseholderQR<Eigen::Ref<Eigen::MatrixXd>> qr(A);
  if (b) *qtb = (qr.householderQ().transpose() * *b).head(n);
  return qr.matrixQR().topRows(n).triangularView<Eigen::Upper>();
}

double conditionOf(const Eigen::VectorXd& s) {
  const double smax = s.size() ? s[0] : 0.0;
  const double smin = s.size() ? s[s.size() - 1] : 0.0;
  return smin > 0 ? smax / smin : std::numeric_limits<double>::infinity();
}

}  // namespace

void solveLeastSquaresInPlace(Eigen::MatrixXd& A, const Eigen::VectorXd& b, double rcond, SvdSolve& out) {
  const Eigen::Index n = A.cols();
  Eigen::VectorXd qtb;
  const Svd svd(reduceToR(A, &b, &qtb), Eigen::ComputeFullU | Eigen::ComputeFullV);
  out.singular_values = svd.singularValues();
  out.V = svd.matrixV();
  out.condition_number = conditionOf(out.singular_values);
  const double smax = n ? out.singular_values[0] : 0.0;
  out.rank = 0;
  Eigen::VectorXd c = svd.matrixU().transpose() * qtb;
  for (Eigen::Index k = 0; k < n; ++k) {
    if (out.singular_values[k] > rcond * smax) {
      c[k] /= out.singular_values[k];
      ++out.rank;
    } else {
      c[k] = 0;
    }
  }
  out.x = out.V * c;
}

void solveLeastSquares(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, double rcond, SvdSolve& out) {
  Eigen::MatrixXd work = A;  // the in-place solve on a copy: one QR instantiation, the same arithmetic
  solveLeastSquaresInPlace(work, b, rcond, out);
}

double conditionNumber(const Eigen::MatrixXd& A) {
  Eigen::MatrixXd work = A;
  return conditionOf(Svd(reduceToR(work, nullptr, nullptr)).singularValues());
}

}  // namespace stewart
