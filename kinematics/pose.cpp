#include "kinematics/pose.hpp"

#include <cmath>
#include <sstream>

namespace stewart {

Mat3 rotationFromEuler(const Vec3& angles) {
  const double ca = std::cos(angles[0]), sa = std::sin(angles[0]);
  const double cb = std::cos(angles[1]), sb = std::sin(angles[1]);
  const double cg = std::cos(angles[2]), sg = std::sin(angles[2]);
  Mat3 R;
  // Eq. 17
  R << cg * cb, cg * sb * sa - sg * ca, cg * sb * ca + sg * sa,  //
      sg * cb, sg * sb * sa + cg * ca, sg * sb * ca - cg * sa,   //
      -sb, cb * sa, cb * ca;
  return R;
}

Mat3 eulerRateToOmega(const Vec3& angles) {
  const double cb = std::cos(angles[1]), sb = std::sin(angles[1]);
  const double cg = std::cos(angles[2]), sg = std::sin(angles[2]);
  Mat3 T;
  // Eq. 5: columns are the axes of α̇ (x after Rz·Ry), β̇ (y after Rz), γ̇ (z).
  T << cg * cb, -sg, 0.0,  //
      sg * cb, cg, 0.0,    //
      -sb, 0.0, 1.0;
  return T;
}

Eigen::Isometry3d toIsometry(const Pose& pose) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = rotationFromEuler(pose.angles);
  T.translation() = pose.t;
  return T;
}

EulerResult eulerFromRotation(const Mat3& R, double cos_limit) {
  EulerResult r;
  if (!R.allFinite()) {
    r.reason = "rotation matrix contains NaN or inf";
    return r;
  }
  const double cb = std::hypot(R(0, 0), R(1, 0));
  if (cb < cos_limit) {
    std::ostringstream os;
    os << "Eq. 19 undefined: beta is within " << std::acos(std::min(1.0, cb)) * 180.0 / M_PI
       << " deg of +/-90 deg (|cos beta| = " << cb << " < " << cos_limit
       << "); alpha and gamma cannot be separated (gimbal lock). Keep |beta| well below 90 deg.";
    r.reason = os.str();
    return r;
  }
  r.angles[1] = std::atan2(-R(2, 0), cb);          // β = asin(−T31)
  r.angles[0] = std::atan2(R(2, 1) / cb, R(2, 2) / cb);  // α
  r.angles[2] = std::atan2(R(1, 0) / cb, R(0, 0) / cb);  // γ
  r.ok = true;
  return r;
}

EulerResult poseFromIsometry(const Eigen::Isometry3d& T, Pose& out, double cos_limit) {
  EulerResult r = eulerFromRotation(T.linear(), cos_limit);
  if (r.ok) {
    out.t = T.translation();  // Eq. 18
    out.angles = r.angles;
  }
  return r;
}

double wrapAngle(double a) {
  a = std::remainder(a, 2.0 * M_PI);
  if (a <= -M_PI) a += 2.0 * M_PI;
  return a;
}

Vec6 poseDifference(const Pose& a, const Pose& b) {
  Vec6 d;
  d.head<3>() = a.t - b.t;
  for (int k = 0; k < 3; ++k) d[3 + k] = wrapAngle(a.angles[k] - b.angles[k]);
  return d;
}

double deg2rad(double deg) { return deg * M_PI / 180.0; }
double rad2deg(double rad) { return rad * 180.0 / M_PI; }

}  // namespace stewart
