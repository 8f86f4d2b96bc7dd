#include "vision/targets/ellipse.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <cmath>

namespace stewart::vision::targets {

Eigen::Matrix2d Ellipse::A() const {
  const double c = std::cos(theta), s = std::sin(theta);
  Eigen::Matrix2d m;
  m << c * a, -s * b, s * a, c * b;
  return m;
}

EllipseFit fitEllipse(const std::vector<Eigen::Vector2d>& pts) {
  EllipseFit out;
  const int n = static_cast<int>(pts.size());
  if (n < 6) return out;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : pts) mean += p;
  mean /= n;
  double scale = 0;
  for (const auto& p : pts) scale += (p - mean).norm();
  scale /= n;
  if (!(scale > 1e-9)) return out;
  // Scatter matrices of D1 = [x², xy, y²] and D2 = [x, y, 1].
  Eigen::Matrix3d S1 = Eigen::Matrix3d::Zero(), S2 = Eigen::Matrix3d::Zero(), S3 = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) {
    const Eigen::Vector2d q = (p - mean) / scale;
    const Eigen::Vector3d d1(q.x() * q.x(), q.x() * q.y(), q.y() * q.y());
    const Eigen::Vector3d d2(q.x(), q.y(), 1.0);
    S1 += d1 * d1.transpose();
    S2 += d1 * d2.transpose();
    S3 += d2 * d2.transpose();
  }
  Eigen::FullPivLU<Eigen::Matrix3d> lu(S3);
  if (!lu.isInvertible()) return out;
  const Eigen::Matrix3d T = -lu.inverse() * S2.transpose();
  const Eigen::Matrix3d M = S1 + S2 * T;
  Eigen::Matrix3d Mc;  // C1⁻¹·M with C1 the ellipse constraint 4ac − b² = 1
  Mc.row(0) = M.row(2) / 2.0;
  Mc.row(1) = -M.row(1);
  Mc.row(2) = M.row(0) / 2.0;
  Eigen::EigenSolver<Eigen::Matrix3d> es(Mc);
  int best = -1;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d v = es.eigenvectors().col(i).real();
    if (4 * v(0) * v(2) - v(1) * v(1) > 0) best = i;
  }
  if (best < 0) return out;
  const Eigen::Vector3d a1 = es.eigenvectors().col(best).real();
  const Eigen::Vector3d a2 = T * a1;
  const double A = a1(0), B = a1(1), C = a1(2), D = a2(0), E = a2(1), F = a2(2);
  // Centre: ∇ = 0.
  const double det = 4 * A * C - B * B;
  const double cx = (B * E - 2 * C * D) / det, cy = (B * D - 2 * A * E) / det;
  const double Fc = F + (D * cx + E * cy) / 2.0;  // conic value at the centre
  Eigen::Matrix2d Q;
  Q << A, B / 2, B / 2, C;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> qs(Q);
  const double l0 = qs.eigenvalues()(0), l1 = qs.eigenvalues()(1);
  const double s0 = -Fc / l0, s1 = -Fc / l1;  // semi-axis² (normalised units)
  if (!(s0 > 0 && s1 > 0)) return out;
  // The larger semi-axis goes with the smaller |λ|.
  const bool first_major = s0 >= s1;
  const Eigen::Vector2d major_dir = qs.eigenvectors().col(first_major ? 0 : 1);
  Ellipse e;
  e.centre = mean + scale * Eigen::Vector2d(cx, cy);
  e.a = scale * std::sqrt(first_major ? s0 : s1);
  e.b = scale * std::sqrt(first_major ? s1 : s0);
  e.theta = std::atan2(major_dir.y(), major_dir.x());
  // First-order geometric residuals |Q(p)| / |∇Q(p)|.
  double ss = 0;
  for (const auto& p : pts) {
    const Eigen::Vector2d q = (p - mean) / scale;
    const double val = A * q.x() * q.x() + B * q.x() * q.y() + C * q.y() * q.y() + D * q.x() + E * q.y() + F;
    const double gx = 2 * A * q.x() + B * q.y() + D, gy = B * q.x() + 2 * C * q.y() + E;
    const double g = std::hypot(gx, gy);
    const double d = g > 0 ? scale * val / g : 0;
    ss += d * d;
  }
  out.ok = std::isfinite(e.a) && std::isfinite(e.b) && std::isfinite(e.centre.x()) && std::isfinite(e.centre.y());
  out.ellipse = e;
  out.rms_residual = std::sqrt(ss / n);
  return out;
}

}  // namespace stewart::vision::targets
