#include "kinematics/safety_envelope.hpp"

#include "common/yaml_util.hpp"

#include <cmath>

namespace stewart {

namespace {
double limitOr(const yaml::Ctx& c, const std::string& k, double fallback) {
  if (!c.has(k)) return fallback;
  const double v = c.child(k).number();
  if (!(v >= 0) || !std::isfinite(v)) c.child(k).fail("a limit: a finite number >= 0 (0: no limit)");
  return v;
}
}  // namespace

SafetyEnvelope safetyEnvelopeFromYaml(const yaml::Ctx& c, const Pose& home) {
  constexpr double kRad = M_PI / 180.0;
  SafetyEnvelope e;
  e.home = home;
  if (c.has("home")) {
    const yaml::Ctx h = c.child("home");
    if (h.has("t_mm")) e.home.t = h.child("t_mm").vec3();
    if (h.has("angles_deg")) e.home.angles = h.child("angles_deg").vec3() * kRad;
  }
  e.max_distance_mm = limitOr(c, "max_distance_mm", 0);
  e.max_rotation_rad = limitOr(c, "max_rotation_deg", 0) * kRad;
  e.max_step_mm = limitOr(c, "max_step_mm", 0);
  e.max_step_rad = limitOr(c, "max_step_deg", 0) * kRad;
  e.max_speed_mm_s = limitOr(c, "max_speed_mm_s", 0);
  e.max_angular_speed_rad_s = limitOr(c, "max_angular_speed_deg_s", 0) * kRad;
  return e;
}

}  // namespace stewart
