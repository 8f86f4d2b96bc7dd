#include "daemon/schedule/dry_run.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace stewart::daemon {

namespace {
constexpr double kDeg = 180.0 / M_PI;

std::string limit(double v, double scale, const char* unit) {
  if (v <= 0) return "none";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3g %s", v * scale, unit);
  return buf;
}
}  // namespace

DryRunReport dryRun(const Geometry& current, const Schedule& schedule, const ScheduleOptions& opt) {
  DryRunReport r;
  Pose from = opt.envelope.home;
  for (const PoseTarget& t : scheduleTargets(current, schedule)) {
    DryRunPose p;
    p.index = t.index;
    p.validation = t.validation;
    p.refused = poseRefusal(current, opt.envelope, from, t.pose, &p.envelope);
    if (p.refused.empty()) {
      from = t.pose;  // the platform would be there next
      r.move_time_s += p.envelope.move_time_s;
      r.max_step_mm = std::max(r.max_step_mm, p.envelope.step_mm);
      r.max_step_rad = std::max(r.max_step_rad, p.envelope.step_rad);
      r.max_distance_mm = std::max(r.max_distance_mm, p.envelope.distance_mm);
      r.max_rotation_rad = std::max(r.max_rotation_rad, p.envelope.rotation_rad);
    } else {
      ++r.refused;
    }
    r.poses.push_back(p);
  }
  return r;
}

std::string formatDryRun(const DryRunReport& r, const SafetyEnvelope& env) {
  std::string out;
  char line[512];
  std::snprintf(line, sizeof line,
                "safety envelope: distance from home %s, rotation from home %s, step %s, rotation step %s, "
                "speed %s, angular speed %s\n",
                limit(env.max_distance_mm, 1, "mm").c_str(), limit(env.max_rotation_rad, kDeg, "deg").c_str(),
                limit(env.max_step_mm, 1, "mm").c_str(), limit(env.max_step_rad, kDeg, "deg").c_str(),
                limit(env.max_speed_mm_s, 1, "mm/s").c_str(), limit(env.max_angular_speed_rad_s, kDeg, "deg/s").c_str());
  out += line;
  out += " pose  set          from home (mm, deg)   step (mm, deg)   move (s)  verdict\n";
  for (const DryRunPose& p : r.poses) {
    const EnvelopeCheck& e = p.envelope;
    std::snprintf(line, sizeof line, "%5d  %-11s  %8.2f %7.2f        %7.2f %6.2f    %7.2f   %s\n", p.index + 1,
                  p.validation ? "validation" : "calibration", e.distance_mm, e.rotation_rad * kDeg, e.step_mm,
                  e.step_rad * kDeg, e.move_time_s, p.refused.empty() ? "ok" : p.refused.c_str());
    out += line;
  }
  std::snprintf(line, sizeof line,
                "%zu poses: %d refused; accepted: largest step %.2f mm / %.2f deg, farthest %.2f mm / %.2f deg from "
                "home, moves %.1f s at the speed limits\n",
                r.poses.size(), r.refused, r.max_step_mm, r.max_step_rad * kDeg, r.max_distance_mm,
                r.max_rotation_rad * kDeg, r.move_time_s);
  out += line;
  return out;
}

}  // namespace stewart::daemon
