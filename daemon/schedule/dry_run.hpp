// The dry run of a schedule ([P1], `stewart-calibd --config rig.yaml --dry-run`): every pose checked
// against the workspace (kinematics/workspace.hpp) and the safety envelope, in the order the daemon
// would request them — the first step from home, then from the last pose that would be requested —
// with the move times at the envelope's speed limits. Nothing is sent.
#pragma once

#include "daemon/schedule/schedule_runner.hpp"

#include <string>
#include <vector>

namespace stewart::daemon {

struct DryRunPose {
  int index = 0;             ///< 0-based over calibration then validation poses
  bool validation = false;
  EnvelopeCheck envelope;    ///< distances, step, move time; its reason when refused
  std::string refused;       ///< "" when the pose would be requested; else why not (workspace or envelope)
};

struct DryRunReport {
  std::vector<DryRunPose> poses;
  int refused = 0;
  double move_time_s = 0;  ///< sum of the accepted moves at the speed limits (0 without them)
  double max_step_mm = 0, max_step_rad = 0, max_distance_mm = 0, max_rotation_rad = 0;  ///< over accepted poses
};

DryRunReport dryRun(const Geometry& current, const Schedule& schedule, const ScheduleOptions& opt);
/// A table of every pose and a summary (what `--dry-run` prints).
std::string formatDryRun(const DryRunReport& r, const SafetyEnvelope& env);

}  // namespace stewart::daemon
