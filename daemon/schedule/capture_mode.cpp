#include "daemon/schedule/capture_mode.hpp"

#include "kinematics/inverse_kinematics.hpp"

namespace stewart::daemon {

const char* toString(ScheduleState s) {
  switch (s) {
    case ScheduleState::Idle: return "IDLE";
    case ScheduleState::Request: return "REQUEST";
    case ScheduleState::Moving: return "MOVING";
    case ScheduleState::Settling: return "SETTLING";
    case ScheduleState::Capturing: return "CAPTURING";
    case ScheduleState::Identifying: return "IDENTIFYING";
    case ScheduleState::Done: return "DONE";
    case ScheduleState::Fault: return "FAULT";
    case ScheduleState::Aborted: return "ABORTED";
    case ScheduleState::WaitingConfirm: return "WAITING_CONFIRM";
    case ScheduleState::WaitingMeasurement: return "WAITING_MEASUREMENT";
  }
  return "?";
}

bool inProgress(ScheduleState s) {
  return driving(s) || s == ScheduleState::WaitingConfirm || s == ScheduleState::WaitingMeasurement;
}

bool driving(ScheduleState s) {
  return s == ScheduleState::Request || s == ScheduleState::Moving || s == ScheduleState::Settling ||
         s == ScheduleState::Capturing;
}

std::vector<PoseTarget> scheduleTargets(const Geometry& current, const Schedule& schedule) {
  std::vector<PoseTarget> targets;
  const int total = static_cast<int>(schedule.calibration.size() + schedule.validation.size());
  auto add = [&](const Pose& p, bool validation) {
    PoseTarget t;
    t.index = static_cast<int>(targets.size());
    t.total = total;
    t.validation = validation;
    t.pose = p;
    t.q_expected = inverseKinematics(current, p).q;
    targets.push_back(t);
  };
  for (const Pose& p : schedule.calibration) add(p, false);
  for (const Pose& p : schedule.validation) add(p, true);
  return targets;
}

}  // namespace stewart::daemon
