#include "daemon/rigid_fit.hpp"

#include <Eigen/SVD>

#include <algorithm>
#include <cmath>

namespace stewart::daemon {

namespace {
Mat3 skew(const Vec3& v) {
  Mat3 s;
  s << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return s;
}
}  // namespace

RigidFitResult rigidFit(const Vec3* a, const Vec3* b, int n, double min_sigma_mm) {
  RigidFitResult r;
  if (n < 3) return r;
  Vec3 ca = Vec3::Zero(), cb = Vec3::Zero();
  for (int i = 0; i < n; ++i) {
    ca += a[i];
    cb += b[i];
  }
  ca /= n;
  cb /= n;
  Mat3 H = Mat3::Zero();
  for (int i = 0; i < n; ++i) H += (a[i] - ca) * (b[i] - cb).transpose();
  const Eigen::JacobiSVD<Mat3> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  if (svd.singularValues()(1) < 1e-9 * std::max(1.0, svd.singularValues()(0))) return r;  // collinear
  Mat3 D = Mat3::Identity();
  if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0) D(2, 2) = -1;
  const Mat3 R = svd.matrixV() * D * svd.matrixU().transpose();
  const Vec3 t = cb - R * ca;
  r.bb_T_aa.linear() = R;
  r.bb_T_aa.translation() = t;

  double ssr = 0;
  for (int i = 0; i < n; ++i) ssr += (b[i] - (R * a[i] + t)).squaredNorm();
  r.rms_mm = std::sqrt(ssr / n);
  const int dof = 3 * n - 6;
  const double sigma2 = std::max(dof > 0 ? ssr / dof : 0.0, min_sigma_mm * min_sigma_mm);

  Pose p;
  const EulerResult e = poseFromIsometry(r.bb_T_aa, p);
  if (!e.ok) return r;
  const Mat3 Tw = eulerRateToOmega(p.angles);
  Mat6 JtJ = Mat6::Zero();
  for (int i = 0; i < n; ++i) {
    Eigen::Matrix<double, 3, 6> J;
    J.leftCols<3>() = Mat3::Identity();
    J.rightCols<3>() = -skew(R * a[i]) * Tw;
    JtJ += J.transpose() * J;
  }
  const Eigen::FullPivLU<Mat6> lu(JtJ);
  if (!lu.isInvertible()) return r;
  r.covariance = sigma2 * lu.inverse();
  r.ok = true;
  return r;
}

}  // namespace stewart::daemon
