#include "kinematics/safety_envelope.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace stewart {

namespace {
constexpr double kDeg = 180.0 / M_PI;

std::string limitText(const char* what, double value, double limit, const char* unit) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "%s %.3f %s exceeds the safety envelope's %.3f %s", what, value, unit, limit, unit);
  return buf;
}
}  // namespace

double rotationBetween(const Pose& a, const Pose& b) {
  // R_a^T·R_b is a rotation by θ with trace 1 + 2·cos θ (R from Eq. 17).
  const Mat3 r = rotationFromEuler(a.angles).transpose() * rotationFromEuler(b.angles);
  const double c = std::clamp((r.trace() - 1.0) / 2.0, -1.0, 1.0);
  return std::acos(c);
}

EnvelopeCheck checkEnvelope(const SafetyEnvelope& env, const Pose& from, const Pose& to) {
  EnvelopeCheck c;
  if (!to.allFinite() || !from.allFinite()) {
    c.reason = "pose is not finite";
    return c;
  }
  c.distance_mm = (to.t - env.home.t).norm();
  c.rotation_rad = rotationBetween(env.home, to);
  c.step_mm = (to.t - from.t).norm();
  c.step_rad = rotationBetween(from, to);
  if (env.max_speed_mm_s > 0) c.move_time_s = c.step_mm / env.max_speed_mm_s;
  if (env.max_angular_speed_rad_s > 0) c.move_time_s = std::max(c.move_time_s, c.step_rad / env.max_angular_speed_rad_s);
  if (env.max_distance_mm > 0 && c.distance_mm > env.max_distance_mm)
    c.reason = limitText("distance from home", c.distance_mm, env.max_distance_mm, "mm");
  else if (env.max_rotation_rad > 0 && c.rotation_rad > env.max_rotation_rad)
    c.reason = limitText("rotation from home", c.rotation_rad * kDeg, env.max_rotation_rad * kDeg, "deg");
  else if (env.max_step_mm > 0 && c.step_mm > env.max_step_mm)
    c.reason = limitText("step", c.step_mm, env.max_step_mm, "mm");
  else if (env.max_step_rad > 0 && c.step_rad > env.max_step_rad)
    c.reason = limitText("rotation step", c.step_rad * kDeg, env.max_step_rad * kDeg, "deg");
  return c;
}

}  // namespace stewart
