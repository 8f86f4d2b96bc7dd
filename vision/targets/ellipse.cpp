#include "vision/targets/ellipse.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>

namespace stewart::vision::targets {

Eigen::Matrix2d Ellipse::A() const {
  const double c = std::cos(theta), s = std::sin(theta);
  Eigen::Matrix2d m;
  m << c * a, -s * b, s * a, c * b;
  return m;
}

SymmetricEigen2 symmetricEigen2(double a, double b, double c) {
  SymmetricEigen2 r;
  const double m = 0.5 * (a + c), d = std::hypot(0.5 * (a - c), b), det = a * c - b * b;
  // The eigenvalue of larger magnitude as m ± d, the other as det / it (no cancellation).
  if (m >= 0) {
    r.hi = m + d;
    r.lo = r.hi != 0 ? det / r.hi : 0.0;
  } else {
    r.lo = m - d;
    r.hi = det / r.lo;
  }
  r.angle = 0.5 * std::atan2(2 * b, a - c);
  return r;
}

namespace {

// Halíř & Flusser's ellipse eigenvector: of Mc = C1⁻¹·M (M = S1 + S2·T positive definite, C1 the constraint
// 4ac − b²) the eigenvector of the one positive eigenvalue — the eigenvalues are real (Mc is similar to the
// symmetric M^½·C1⁻¹·M^½) and, by C1's inertia (one positive, two negative), exactly one is positive, so it
// is the largest. In closed form: the characteristic cubic's largest root (trigonometric form, polished by
// one Newton step), then the null vector of Mc − λI as the longest cross product of two of its rows.
// False where that does not give a vector with 4ac − b² > 0 (the caller then uses the general solver).
bool ellipseEigenvector(const Eigen::Matrix3d& Mc, Eigen::Vector3d& v) {
  // λ³ + p2·λ² + p1·λ + p0 = 0.
  const double p2 = -Mc.trace();
  const double p1 = Mc(0, 0) * Mc(1, 1) - Mc(0, 1) * Mc(1, 0) + Mc(0, 0) * Mc(2, 2) - Mc(0, 2) * Mc(2, 0) +
                    Mc(1, 1) * Mc(2, 2) - Mc(1, 2) * Mc(2, 1);
  const double p0 = -Mc.determinant();
  // λ = t − p2/3: t³ + p·t + q = 0; three real roots need p < 0.
  const double p = p1 - p2 * p2 / 3.0, q = 2.0 * p2 * p2 * p2 / 27.0 - p2 * p1 / 3.0 + p0;
  if (!(p < 0)) return false;
  const double arg = std::clamp(1.5 * q / p * std::sqrt(-3.0 / p), -1.0, 1.0);
  double lambda = 2.0 * std::sqrt(-p / 3.0) * std::cos(std::acos(arg) / 3.0) - p2 / 3.0;
  const double f = ((lambda + p2) * lambda + p1) * lambda + p0, df = (3.0 * lambda + 2.0 * p2) * lambda + p1;
  if (df != 0) lambda -= f / df;
  const Eigen::Matrix3d R = Mc - lambda * Eigen::Matrix3d::Identity();
  const Eigen::Vector3d c[3] = {R.row(0).cross(R.row(1)), R.row(0).cross(R.row(2)), R.row(1).cross(R.row(2))};
  int k = 0;
  for (int i = 1; i < 3; ++i)
    if (c[i].squaredNorm() > c[k].squaredNorm()) k = i;
  if (!(c[k].squaredNorm() > 0)) return false;
  v = c[k].normalized();
  return 4 * v(0) * v(2) - v(1) * v(1) > 0;
}

}  // namespace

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
  // S3 = Σ (x, y, 1)(x, y, 1)ᵀ: its determinant is n³ times that of the points' normalised scatter.
  const double det3 = S3.determinant(), nn = S3(2, 2);
  if (!(std::abs(det3) > 1e-12 * nn * nn * nn)) return out;
  const Eigen::Matrix3d T = -S3.inverse() * S2.transpose();  // 3×3: cofactors
  const Eigen::Matrix3d M = S1 + S2 * T;
  Eigen::Matrix3d Mc;  // C1⁻¹·M with C1 the ellipse constraint 4ac − b² = 1
  Mc.row(0) = M.row(2) / 2.0;
  Mc.row(1) = -M.row(1);
  Mc.row(2) = M.row(0) / 2.0;
  Eigen::Vector3d a1;
  if (!ellipseEigenvector(Mc, a1)) {  // not three real eigenvalues in closed form: the general solver
    Eigen::EigenSolver<Eigen::Matrix3d> es(Mc);
    int best = -1;
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector3d v = es.eigenvectors().col(i).real();
      if (4 * v(0) * v(2) - v(1) * v(1) > 0) best = i;
    }
    if (best < 0) return out;
    a1 = es.eigenvectors().col(best).real();
  }
  const Eigen::Vector3d a2 = T * a1;
  const double A = a1(0), B = a1(1), C = a1(2), D = a2(0), E = a2(1), F = a2(2);
  // Centre: ∇ = 0.
  const double det = 4 * A * C - B * B;
  const double cx = (B * E - 2 * C * D) / det, cy = (B * D - 2 * A * E) / det;
  const double Fc = F + (D * cx + E * cy) / 2.0;  // conic value at the centre
  const SymmetricEigen2 qs = symmetricEigen2(A, B / 2, C);  // Q = [A B/2; B/2 C]
  const double s0 = -Fc / qs.lo, s1 = -Fc / qs.hi;  // semi-axis² (normalised units)
  if (!(s0 > 0 && s1 > 0)) return out;
  // The larger semi-axis goes with the smaller |λ|.
  const bool first_major = s0 >= s1;
  Ellipse e;
  e.centre = mean + scale * Eigen::Vector2d(cx, cy);
  e.a = scale * std::sqrt(first_major ? s0 : s1);
  e.b = scale * std::sqrt(first_major ? s1 : s0);
  e.theta = first_major ? qs.loAngle() : qs.angle;
  // First-order geometric residuals |Q(p)| / |∇Q(p)|.
  double ss = 0;
  for (const auto& p : pts) {
    const Eigen::Vector2d q = (p - mean) / scale;
    const double val = A * q.x() * q.x() + B * q.x() * q.y() + C * q.y() * q.y() + D * q.x() + E * q.y() + F;
    const double gx = 2 * A * q.x() + B * q.y() + D, gy = B * q.x() + 2 * C * q.y() + E;
    const double g = std::sqrt(gx * gx + gy * gy);
    const double d = g > 0 ? scale * val / g : 0;
    ss += d * d;
  }
  out.ok = std::isfinite(e.a) && std::isfinite(e.b) && std::isfinite(e.centre.x()) && std::isfinite(e.centre.y());
  out.ellipse = e;
  out.rms_residual = std::sqrt(ss / n);
  return out;
}

}  // namespace stewart::vision::targets
