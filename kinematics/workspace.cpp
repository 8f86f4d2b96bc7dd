#include "kinematics/workspace.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace stewart {

double segmentDistance(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1) {
  const Vec3 d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0, t = 0;
  if (a <= 1e-300 && e <= 1e-300) return r.norm();
  if (a <= 1e-300) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= 1e-300) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > 1e-300 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0) {
        t = 0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1) {
        t = 1;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return ((p0 + s * d1) - (q0 + t * d2)).norm();
}

namespace {
double angleBetween(const Vec3& a, const Vec3& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}
}  // namespace

WorkspaceCheck checkWorkspace(const Geometry& g, const Pose& pose) {
  WorkspaceCheck c;
  if (!pose.allFinite()) {
    c.violations = kWsInvalid;
    return c;
  }
  const Mat3 R = rotationFromEuler(pose.angles);
  LegState st;
  computeLegState(g, pose, R, st);
  std::array<Vec3, kLegs> top;
  for (int i = 0; i < kLegs; ++i) {
    top[i] = pose.t + st.RA[i];
    c.q[i] = g.actuatorReading(i, st.length[i]);
    if ((g.limits.q_min && c.q[i] < *g.limits.q_min) || (g.limits.q_max && c.q[i] > *g.limits.q_max))
      c.violations |= kWsStroke;
    const double ab = angleBetween(st.s[i], g.base_axis[i]);
    const double ap = angleBetween(-st.s[i], R * g.platform_axis[i]);
    c.max_base_joint_angle = std::max(c.max_base_joint_angle, ab);
    c.max_platform_joint_angle = std::max(c.max_platform_joint_angle, ap);
  }
  if (g.limits.base_joint_cone && c.max_base_joint_angle > *g.limits.base_joint_cone)
    c.violations |= kWsBaseJoint;
  if (g.limits.platform_joint_cone && c.max_platform_joint_angle > *g.limits.platform_joint_cone)
    c.violations |= kWsPlatformJoint;
  c.min_leg_distance = std::numeric_limits<double>::infinity();
  for (int i = 0; i < kLegs; ++i)
    for (int j = i + 1; j < kLegs; ++j)
      c.min_leg_distance =
          std::min(c.min_leg_distance, segmentDistance(g.B[i], top[i], g.B[j], top[j]));
  if (g.limits.leg_diameter && c.min_leg_distance < *g.limits.leg_diameter)
    c.violations |= kWsLegInterference;
  return c;
}

std::string describe(const Geometry& g, const WorkspaceCheck& c) {
  if (c.ok()) return "inside the workspace";
  std::ostringstream os;
  const char* sep = "";
  if (c.violations & kWsInvalid) return "pose contains NaN or inf";
  if (c.violations & kWsStroke) {
    for (int i = 0; i < kLegs; ++i) {
      if (g.limits.q_min && c.q[i] < *g.limits.q_min) {
        os << sep << "leg " << i + 1 << " stroke: q = " << c.q[i] << " mm < min " << *g.limits.q_min << " mm";
        sep = "; ";
      }
      if (g.limits.q_max && c.q[i] > *g.limits.q_max) {
        os << sep << "leg " << i + 1 << " stroke: q = " << c.q[i] << " mm > max " << *g.limits.q_max << " mm";
        sep = "; ";
      }
    }
  }
  if (c.violations & kWsBaseJoint) {
    os << sep << "base joint angle " << rad2deg(c.max_base_joint_angle) << " deg > cone "
       << rad2deg(*g.limits.base_joint_cone) << " deg";
    sep = "; ";
  }
  if (c.violations & kWsPlatformJoint) {
    os << sep << "platform joint angle " << rad2deg(c.max_platform_joint_angle) << " deg > cone "
       << rad2deg(*g.limits.platform_joint_cone) << " deg";
    sep = "; ";
  }
  if (c.violations & kWsLegInterference)
    os << sep << "legs interfere: axes " << c.min_leg_distance << " mm apart < leg diameter "
       << *g.limits.leg_diameter << " mm";
  return os.str();
}

}  // namespace stewart
