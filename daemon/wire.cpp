#include "daemon/wire.hpp"

#include "daemon/calibration_loop.hpp"

#include <stewart/command_t.hpp>

namespace stewart::daemon {

static_assert(command::kStart == stewart::command_t::COMMAND_START &&
                  command::kAbort == stewart::command_t::COMMAND_ABORT &&
                  command::kReset == stewart::command_t::COMMAND_RESET &&
                  command::kIdentifyNow == stewart::command_t::COMMAND_IDENTIFY_NOW &&
                  command::kSkipPose == stewart::command_t::COMMAND_SKIP_POSE &&
                  command::kContinue == stewart::command_t::COMMAND_CONTINUE,
              "daemon/calibration_loop.hpp's command codes are stewart.command_t's");

void fillMeasuredPose(const Measurement& m, const LegLookup& legs, std::int64_t utime, std::int64_t seq,
                      stewart::measured_pose_t& pose) {
  pose.utime = utime;
  pose.seq = seq;
  pose.status = static_cast<std::int8_t>(m.status);
  pose.reason = m.reason;
  for (int i = 0; i < 3; ++i) {
    pose.t_mm[i] = m.pose.t(i);
    pose.angles_rad[i] = m.pose.angles(i);
  }
  pose.quaternion[0] = m.quaternion.w();
  pose.quaternion[1] = m.quaternion.x();
  pose.quaternion[2] = m.quaternion.y();
  pose.quaternion[3] = m.quaternion.z();
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 6; ++c) pose.covariance[r][c] = m.covariance(r, c);
  pose.rms_residual_mm = m.rms_residual_mm;
  pose.n_targets = m.n_targets;
  pose.target_ids.assign(m.target_ids.begin(), m.target_ids.begin() + m.n_targets);
  pose.legs_status = static_cast<std::int8_t>(legs.status);
  for (int i = 0; i < kLegs; ++i) pose.q_mm[i] = legs.q(i);
}

std::int8_t wireState(ScheduleState s) {
  using S = stewart::schedule_status_t;
  switch (s) {
    case ScheduleState::Idle: return S::STATE_IDLE;
    case ScheduleState::Request: return S::STATE_REQUEST;
    case ScheduleState::Moving: return S::STATE_MOVING;
    case ScheduleState::Settling: return S::STATE_SETTLING;
    case ScheduleState::Capturing: return S::STATE_CAPTURING;
    case ScheduleState::Identifying: return S::STATE_IDENTIFYING;
    case ScheduleState::Done: return S::STATE_DONE;
    case ScheduleState::Fault: return S::STATE_FAULT;
    case ScheduleState::Aborted: return S::STATE_ABORTED;
    case ScheduleState::WaitingConfirm: return S::STATE_WAITING_CONFIRM;
    case ScheduleState::WaitingMeasurement: return S::STATE_WAITING_MEASUREMENT;
  }
  return S::STATE_FAULT;
}

bool drivesPlatform(const stewart::schedule_status_t& m) {
  using S = stewart::schedule_status_t;
  return !m.passive && (m.state == S::STATE_REQUEST || m.state == S::STATE_MOVING || m.state == S::STATE_SETTLING ||
                        m.state == S::STATE_CAPTURING || m.state == S::STATE_WAITING_CONFIRM ||
                        m.state == S::STATE_WAITING_MEASUREMENT);  // holding at home is driving: it owns the platform
}

void fillPoseRequest(const PoseRequest& r, stewart::pose_request_t& m) {
  const PoseTarget& t = r.target;
  m.utime = r.utime;
  m.calibration_id = r.calibration_id;
  m.index = t.index;
  m.total = t.total;
  m.validation = t.validation;
  for (int k = 0; k < 3; ++k) {
    m.t_mm[k] = t.pose.t(k);
    m.angles_rad[k] = t.pose.angles(k);
  }
  for (int i = 0; i < kLegs; ++i) m.q_expected_mm[i] = t.q_expected(i);
  m.leg_tolerance_mm = r.leg_tolerance_mm;
  m.max_speed_mm_s = t.max_speed_mm_s;
  m.max_angular_speed_rad_s = t.max_angular_speed_rad_s;
}

void fillScheduleStatus(const ScheduleReport& r, stewart::schedule_status_t& m) {
  m.utime = r.utime;
  m.calibration_id = r.calibration_id;
  m.state = wireState(r.state);
  m.state_name = toString(r.state);
  m.passive = r.passive;
  m.index = r.index;
  m.total = r.total;
  m.captured_calibration = r.captured_calibration;
  m.captured_validation = r.captured_validation;
  m.skipped = r.skipped;
  m.message = r.message;
}

void fillParams(const ParameterSet& p, stewart::kinematic_params_t& m) {
  using K = stewart::kinematic_params_t;
  m = K{};
  m.utime = p.utime;
  m.calibration_id = p.calibration_id;
  m.source = p.identified ? K::SOURCE_IDENTIFIED : K::SOURCE_NOMINAL;
  const Geometry& g = p.geometry;
  m.platform = g.name;
  for (int i = 0; i < kLegs; ++i) {
    const auto ii = static_cast<std::size_t>(i);
    for (int k = 0; k < 3; ++k) {
      m.base_joints_mm[i][k] = g.B[ii](k);
      m.platform_joints_mm[i][k] = g.A[ii](k);
    }
    m.initial_offsets_mm[i] = g.S[ii];
    m.actuator_scale[i] = g.k[ii];  // k_i of the paper+scale model (leg length = S_i + q_i·(1 + k_i)); 0 for the paper model
  }
  m.r_a_mm = g.r_a();
  for (int k = 0; k < kParams; ++k) m.delta_zeta_mm[k] = p.delta_zeta[k];
  m.model = p.model;
  if (!p.has_figures) return;
  const IdentificationFigures& f = p.figures;
  for (int k = 0; k < kParams; ++k) m.std_dev_mm[k] = f.std_dev[k];
  for (int i = 0; i < kLegs; ++i) m.actuator_scale_std_dev[i] = f.actuator_scale_std_dev(i);
  m.n_poses = f.n_poses;
  m.n_validation = f.n_validation;
  m.iterations = f.iterations;
  m.condition_number = f.condition_number;
  m.before_mean_mm = f.validation.before.mean_mm;
  m.before_max_mm = f.validation.before.max_mm;
  m.after_mean_mm = f.validation.after.mean_mm;
  m.after_max_mm = f.validation.after.max_mm;
  m.before_mean_deg = f.validation.before.mean_deg;
  m.before_max_deg = f.validation.before.max_deg;
  m.after_mean_deg = f.validation.after.mean_deg;
  m.after_max_deg = f.validation.after.max_deg;
}

void WireOut::poseRequest(const PoseRequest& r) {
  stewart::pose_request_t m;
  fillPoseRequest(r, m);
  out_.send(channels_.pose_request, m, m.utime);
}

void WireOut::scheduleStatus(const ScheduleReport& r) {
  stewart::schedule_status_t m;
  fillScheduleStatus(r, m);
  out_.send(channels_.schedule_status, m, m.utime);
}

void WireOut::parameters(const ParameterSet& p) {
  stewart::kinematic_params_t m;
  fillParams(p, m);
  out_.send(channels_.params, m, m.utime);
}

// Declared with the loop (daemon/calibration_loop.hpp); here, where the wire is, so that the loop
// itself compiles without LCM.
CalibrationLoop::CalibrationLoop(CalibrationSetup setup, MessageOut& out)
    : CalibrationLoop(std::move(setup), nullptr, std::make_unique<WireOut>(setup.channels, out)) {}

}  // namespace stewart::daemon
