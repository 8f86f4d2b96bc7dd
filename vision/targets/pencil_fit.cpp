#include "vision/targets/pencil_fit.hpp"

#include <Eigen/Eigenvalues>

#include <cmath>

namespace stewart::vision::targets {

bool fitPencil(const std::vector<Eigen::Vector2d>& pts, const std::vector<double>& rhos, Eigen::Vector3d& m,
               Eigen::Matrix3d& JtJ, double& ss) {
  const std::size_t n = pts.size();
  for (int it = 0; it < 6; ++it) {
    JtJ.setZero();
    Eigen::Vector3d Jtr = Eigen::Vector3d::Zero();
    ss = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector3d q(pts[i].x(), pts[i].y(), 1.0);
      const double rho = rhos[i], k = rho * rho - 1.0, mq = m.dot(q);
      const double res = (q.x() * q.x() + q.y() * q.y() - 1.0 - k * mq * mq) / (2.0 * rho);
      const Eigen::Vector3d J = (-2.0 * k * mq / (2.0 * rho)) * q;
      JtJ += J * J.transpose();
      Jtr += J * res;
      ss += res * res;
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(JtJ);
    if (!(es.eigenvalues()(0) > 1e-6 * es.eigenvalues()(2))) return false;
    m -= es.eigenvectors() * es.eigenvalues().cwiseInverse().asDiagonal() * es.eigenvectors().transpose() * Jtr;
  }
  return std::isfinite(m.squaredNorm());
}

}  // namespace stewart::vision::targets
