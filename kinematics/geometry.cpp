#include "kinematics/geometry.hpp"

#include <Eigen/SVD>

#include <cmath>
#include <sstream>

namespace stewart {

Geometry::Geometry() {
  for (int i = 0; i < kLegs; ++i) {
    B[i].setZero();
    A[i].setZero();
    S[i] = 0.0;
    k[i] = 0.0;
    base_axis[i] = Vec3::UnitZ();
    platform_axis[i] = -Vec3::UnitZ();
  }
}

double Geometry::r_a() const { return fitCircle3d(A.data(), kLegs).radius; }

double Geometry::platformScale() const {
  Vec3 c = Vec3::Zero();
  for (const Vec3& a : A) c += a;
  c /= kLegs;
  double ss = 0;
  for (const Vec3& a : A) ss += (a - c).squaredNorm();
  return std::sqrt(ss / kLegs);
}

Vec42 Geometry::parameters() const {
  Vec42 z;
  for (int i = 0; i < kLegs; ++i) {
    z.segment<3>(kParamsPerLeg * i) = B[i];
    z.segment<3>(kParamsPerLeg * i + 3) = A[i];
    z[kParamsPerLeg * i + 6] = S[i];
  }
  return z;
}

Geometry Geometry::withParameters(const Vec42& z) const {
  Geometry g = *this;
  for (int i = 0; i < kLegs; ++i) {
    g.B[i] = z.segment<3>(kParamsPerLeg * i);
    g.A[i] = z.segment<3>(kParamsPerLeg * i + 3);
    g.S[i] = z[kParamsPerLeg * i + 6];
  }
  return g;
}

bool Geometry::hasActuatorScale() const {
  for (double v : k)
    if (v != 0.0) return true;
  return false;
}

std::string Geometry::validate() const {
  std::ostringstream os;
  for (int i = 0; i < kLegs; ++i) {
    if (!B[i].allFinite()) os << "base joint B" << i + 1 << " is not finite";
    else if (!A[i].allFinite()) os << "platform joint A" << i + 1 << " is not finite";
    else if (!std::isfinite(S[i])) os << "initial offset S" << i + 1 << " is not finite";
    else if (S[i] <= 0.0) os << "initial offset S" << i + 1 << " = " << S[i] << " mm must be > 0";
    else if (!std::isfinite(k[i]) || std::abs(k[i]) >= 0.5)
      os << "actuator scale k" << i + 1 << " = " << k[i] << " must be finite and within (-0.5, 0.5)";
    else if (base_axis[i].norm() < 0.5 || !base_axis[i].allFinite())
      os << "base joint axis " << i + 1 << " must be a unit vector";
    else if (platform_axis[i].norm() < 0.5 || !platform_axis[i].allFinite())
      os << "platform joint axis " << i + 1 << " must be a unit vector";
    if (os.tellp() > 0) return os.str();
    for (int j = 0; j < i; ++j) {
      if ((B[i] - B[j]).norm() < 1e-6) {
        os << "base joints B" << j + 1 << " and B" << i + 1 << " coincide";
        return os.str();
      }
      if ((A[i] - A[j]).norm() < 1e-6) {
        os << "platform joints A" << j + 1 << " and A" << i + 1 << " coincide";
        return os.str();
      }
    }
  }
  const double ra = r_a();
  if (!(ra > 1e-3) || !std::isfinite(ra))
    return "the platform joints A_i do not span a circle (r_a = " + std::to_string(ra) + " mm)";
  if (!home.allFinite()) return "home pose is not finite";
  if (limits.q_min && limits.q_max && *limits.q_min >= *limits.q_max)
    return "limits: stroke minimum must be below maximum";
  return {};
}

CircleFit fitCircle3d(const Vec3* p, int n) {
  CircleFit fit;
  if (n < 3) return fit;
  Vec3 c = Vec3::Zero();
  for (int k = 0; k < n; ++k) c += p[k];
  c /= n;
  Eigen::MatrixXd M(n, 3);
  for (int k = 0; k < n; ++k) M.row(k) = (p[k] - c).transpose();
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(M, Eigen::ComputeFullV);
  const Vec3 u = svd.matrixV().col(0), v = svd.matrixV().col(1);
  fit.normal = svd.matrixV().col(2);
  // Kåsa: x² + y² = 2a·x + 2b·y + c, r² = c + a² + b².
  Eigen::MatrixXd K(n, 3);
  Eigen::VectorXd rhs(n), x(n), y(n);
  for (int k = 0; k < n; ++k) {
    const Vec3 d = p[k] - c;
    x[k] = d.dot(u);
    y[k] = d.dot(v);
    K(k, 0) = 2 * x[k];
    K(k, 1) = 2 * y[k];
    K(k, 2) = 1;
    rhs[k] = x[k] * x[k] + y[k] * y[k];
  }
  Eigen::Vector3d s = K.colPivHouseholderQr().solve(rhs);
  double a = s[0], b = s[1], r = std::sqrt(std::max(0.0, s[2] + a * a + b * b));
  // Gauss–Newton on the geometric distances |p − c| − r.
  for (int it = 0; it < 20; ++it) {
    Eigen::MatrixXd J(n, 3);
    Eigen::VectorXd f(n);
    for (int k = 0; k < n; ++k) {
      const double dx = x[k] - a, dy = y[k] - b, d = std::hypot(dx, dy);
      f[k] = d - r;
      J(k, 0) = d > 0 ? -dx / d : 0;
      J(k, 1) = d > 0 ? -dy / d : 0;
      J(k, 2) = -1;
    }
    const Eigen::Vector3d step = J.colPivHouseholderQr().solve(-f);
    a += step[0];
    b += step[1];
    r += step[2];
    if (step.norm() < 1e-14 * std::max(1.0, r)) break;
  }
  double ss = 0;
  for (int k = 0; k < n; ++k) {
    const double e = std::hypot(x[k] - a, y[k] - b) - r;
    ss += e * e;
  }
  fit.centre = c + a * u + b * v;
  fit.radius = r;
  fit.rms_residual = std::sqrt(ss / n);
  return fit;
}

std::string parameterName(int k) {
  const int leg = k / kParamsPerLeg + 1, j = k % kParamsPerLeg;
  static const char* axis = "xyz";
  if (j < 3) return "B" + std::to_string(leg) + "." + axis[j];
  if (j < 6) return "A" + std::to_string(leg) + "." + axis[j - 3];
  return "S" + std::to_string(leg);
}

}  // namespace stewart
