#include "kinematics/least_squares.hpp"

#include <Eigen/QR>
#include <Eigen/SVD>

#include <limits>

namespace stewart {

namespace {

template <class QR>
void solveFromQr(const QR& qr, const Eigen::VectorXd& b, double rcond, SvdSolve& out) {
  const Eigen::Index n = qr.matrixQR().cols();
  const Eigen::MatrixXd R = qr.matrixQR().topRows(n).template triangularView<Eigen::Upper>();
  const Eigen::VectorXd qtb = (qr.householderQ().transpose() * b).head(n);
  Eigen::BDCSVD<Eigen::MatrixXd> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  out.singular_values = svd.singularValues();
  out.V = svd.matrixV();
  const double smax = out.singular_values.size() ? out.singular_values[0] : 0.0;
  const double smin = out.singular_values.size() ? out.singular_values[n - 1] : 0.0;
  out.condition_number = smin > 0 ? smax / smin : std::numeric_limits<double>::infinity();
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

}  // namespace

void solveLeastSquares(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, double rcond, SvdSolve& out) {
  solveFromQr(Eigen::HouseholderQR<Eigen::MatrixXd>(A), b, rcond, out);
}

void solveLeastSquaresInPlace(Eigen::MatrixXd& A, const Eigen::VectorXd& b, double rcond, SvdSolve& out) {
  solveFromQr(Eigen::HouseholderQR<Eigen::Ref<Eigen::MatrixXd>>(A), b, rcond, out);
}

double conditionNumber(const Eigen::MatrixXd& A) {
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(A);
  const Eigen::MatrixXd R = qr.matrixQR().topRows(A.cols()).triangularView<Eigen::Upper>();
  const Eigen::VectorXd s = Eigen::BDCSVD<Eigen::MatrixXd>(R).singularValues();
  return s[s.size() - 1] > 0 ? s[0] / s[s.size() - 1] : std::numeric_limits<double>::infinity();
}

}  // namespace stewart
