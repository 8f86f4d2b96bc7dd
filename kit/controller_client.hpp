// The controller side of stewart-calib in one header (kit/README.md): what a platform controller does to take
// part in a calibration —
//   1. publish its actuator readings q_i at its own rate           (stewart.leg_readings_t, STEWART_LEGS)
//   2. obey, or refuse with a reason, the daemon's pose requests   (stewart.pose_request_t, STEWART_POSE_REQUEST)
//   3. take the latched kinematic parameters and move with them    (stewart.kinematic_params_t, STEWART_KINEMATIC_PARAMS):
//      leg targets by IK with the identified geometry (Eq. 1; q_i = (L_i − S_i) / (1 + k_i)).
//   4. stop when the daemon aborts: a schedule status ABORTED (the watchdog, an operator's ABORT, the safety
//      envelope's end of a run) for the session whose poses it drives calls the abort handler (stewart.schedule_status_t).
// Every request carries the safety envelope's speed limits (PoseCommand::max_speed_mm_s, 0 = none): the
// controller moves no faster than those (docs/bringup.md).
// A refusal is reported the way the daemon and lcm-spy read it: controller_message of every following leg
// reading says why, until a request is obeyed. Header-only over the installed kinematics library and the
// generated LCM types (find_package(stewart_calib) -> stewart_calib::stewart_controller_kit).
#pragma once

#include "kinematics/geometry.hpp"
#include "kinematics/inverse_kinematics.hpp"
#include "kinematics/workspace.hpp"

#include <lcm/lcm-cpp.hpp>
#include <stewart/kinematic_params_t.hpp>
#include <stewart/leg_readings_t.hpp>
#include <stewart/pose_request_t.hpp>
#include <stewart/schedule_status_t.hpp>

#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>

namespace stewart::kit {

/// Channels of config/rig.yaml (`channels.legs`, `channels.pose_request`, `channels.params`).
struct Channels {
  std::string legs = "STEWART_LEGS";
  std::string pose_request = "STEWART_POSE_REQUEST";
  std::string params = "STEWART_KINEMATIC_PARAMS";
  std::string schedule_status = "STEWART_SCHEDULE_STATUS";
};

/// One pose request as the controller sees it, with its leg targets from the controller's current geometry.
struct PoseCommand {
  std::string calibration_id;
  int index = 0, total = 0;
  bool validation = false;
  Pose X;                                    ///< target pose of {A} in {B}
  LegVector q_target = LegVector::Zero();    ///< IK (Eq. 1) with geometry(): what to drive the actuators to
  LegVector q_expected = LegVector::Zero();  ///< what the daemon expects with its parameters
  double leg_tolerance_mm = 0;
  double max_speed_mm_s = 0;           ///< the safety envelope's limits for this move (0: no limit)
  double max_angular_speed_rad_s = 0;
};

/// Parameters of one kinematic_params_t, applied.
struct AppliedParams {
  std::string calibration_id;  ///< "" for the nominal parameters
  bool identified = false;     ///< SOURCE_IDENTIFIED
  std::string model;           ///< "paper", "paper+scale" or ""
};

/// Builds the geometry a kinematic_params_t describes: B_i, A_i, S_i and k_i of the message, everything else
/// (name, joint axes, limits, home) from `base`. Empty string when valid, else why not (and `out` untouched).
inline std::string geometryFromParams(const Geometry& base, const kinematic_params_t& m, Geometry& out) {
  Geometry g = base;
  for (int i = 0; i < kLegs; ++i) {
    g.B[i] = Vec3(m.base_joints_mm[i][0], m.base_joints_mm[i][1], m.base_joints_mm[i][2]);
    g.A[i] = Vec3(m.platform_joints_mm[i][0], m.platform_joints_mm[i][1], m.platform_joints_mm[i][2]);
    g.S[i] = m.initial_offsets_mm[i];
    g.k[i] = m.actuator_scale[i];
  }
  const std::string bad = g.validate();
  if (!bad.empty()) return bad;
  out = std::move(g);
  return {};
}

class ControllerClient {
 public:
  /// Decides on a request the geometry allows: return "" to obey (the actuators go to cmd.q_target), or the
  /// reason for refusing it.
  using PoseHandler = std::function<std::string(const PoseCommand& cmd)>;
  using ParamsHandler = std::function<void(const AppliedParams& p, const Geometry& g)>;
  /// The daemon aborted the session the controller drives for (calibration id, the status message: why).
  using AbortHandler = std::function<void(const std::string& calibration_id, const std::string& why)>;

  /// `nominal`: the platform file the daemon was configured with (loadGeometry), used until parameters arrive
  /// and for what the message does not carry (limits, joint axes, home).
  ControllerClient(lcm::LCM& lcm, Geometry nominal, Channels channels = {})
      : lcm_(lcm), nominal_(std::move(nominal)), current_(nominal_), channels_(std::move(channels)) {
    lcm_.subscribe(channels_.pose_request, &ControllerClient::onPoseRequest, this);
    lcm_.subscribe(channels_.params, &ControllerClient::onParams, this);
    lcm_.subscribe(channels_.schedule_status, &ControllerClient::onScheduleStatus, this);
  }
  ControllerClient(const ControllerClient&) = delete;
  ControllerClient& operator=(const ControllerClient&) = delete;

  void onPose(PoseHandler h) { pose_handler_ = std::move(h); }
  void onParamsApplied(ParamsHandler h) { params_handler_ = std::move(h); }
  void onAbort(AbortHandler h) { abort_handler_ = std::move(h); }

  /// 1. One reading of the six actuators (mm) at utime (µs since the epoch). Returns LCM's publish result (0 = sent).
  int publishLegs(std::int64_t utime, const LegVector& q, std::int8_t state = leg_readings_t::STATE_UNKNOWN) {
    leg_readings_t m;
    m.utime = utime;
    m.seq = ++seq_;
    for (int i = 0; i < kLegs; ++i) m.q_mm[i] = q[i];
    m.controller_state = state;
    m.controller_message = message_;
    return lcm_.publish(channels_.legs, &m);
  }

  /// Waits up to timeout_ms for messages and handles them (lcm::LCM::handleTimeout).
  int handle(int timeout_ms) { return lcm_.handleTimeout(timeout_ms); }

  /// 2. The checks a request passes before the handler sees it: finite, IK, workspace of geometry().
  /// Empty when the pose can be driven to, else the reason.
  std::string check(const Pose& X, LegVector* q = nullptr) const {
    const IkResult ik = inverseKinematics(current_, X);
    if (!ik.ok) return ik.reason;
    const WorkspaceCheck ws = checkWorkspace(current_, X);
    if (!ws.ok()) return "outside the workspace of '" + current_.name + "': " + describe(current_, ws);
    if (q) *q = ik.q;
    return {};
  }

  /// 3. The geometry the controller moves with: the nominal one, or the last parameters received.
  const Geometry& geometry() const { return current_; }
  const AppliedParams& params() const { return applied_; }
  /// Leg targets of a pose with geometry() (Eq. 1, k_i included).
  IkResult legTargets(const Pose& X) const { return inverseKinematics(current_, X); }

  /// controller_message of the leg readings: the last refusal, "" after an obeyed request.
  const std::string& message() const { return message_; }
  int obeyed() const { return obeyed_; }
  int refused() const { return refused_; }
  int paramsApplied() const { return params_applied_; }
  int aborts() const { return aborts_; }
  const std::string& paramsError() const { return params_error_; }

 private:
  void onPoseRequest(const lcm::ReceiveBuffer*, const std::string&, const pose_request_t* m) {
    PoseCommand cmd;
    cmd.calibration_id = m->calibration_id;
    cmd.index = m->index;
    cmd.total = m->total;
    cmd.validation = m->validation;
    cmd.X.t = Vec3(m->t_mm[0], m->t_mm[1], m->t_mm[2]);
    cmd.X.angles = Vec3(m->angles_rad[0], m->angles_rad[1], m->angles_rad[2]);
    for (int i = 0; i < kLegs; ++i) cmd.q_expected[i] = m->q_expected_mm[i];
    cmd.leg_tolerance_mm = m->leg_tolerance_mm;
    cmd.max_speed_mm_s = m->max_speed_mm_s;
    cmd.max_angular_speed_rad_s = m->max_angular_speed_rad_s;
    driving_for_ = m->calibration_id;
    std::string why = check(cmd.X, &cmd.q_target);
    if (why.empty() && pose_handler_) why = pose_handler_(cmd);
    const std::string pose = "pose " + std::to_string(cmd.index + 1) + "/" + std::to_string(cmd.total);
    if (why.empty()) {
      ++obeyed_;
      message_.clear();
    } else {
      ++refused_;
      message_ = "pose request refused: " + pose + ": " + why;
    }
  }

  void onScheduleStatus(const lcm::ReceiveBuffer*, const std::string&, const schedule_status_t* m) {
    // Once per session: ABORTED comes again with every status period.
    if (m->state != schedule_status_t::STATE_ABORTED || m->calibration_id != driving_for_) return;
    driving_for_.clear();
    ++aborts_;
    if (abort_handler_) abort_handler_(m->calibration_id, m->message);
  }

  void onParams(const lcm::ReceiveBuffer*, const std::string&, const kinematic_params_t* m) {
    // Latched: the same parameters come again every status period; apply a set once.
    if (have_params_ && m->calibration_id == last_.calibration_id && m->source == last_.source &&
        sameParameters(*m, last_))
      return;
    Geometry g;
    const std::string bad = geometryFromParams(nominal_, *m, g);
    if (!bad.empty()) {
      params_error_ = "kinematic parameters '" + m->calibration_id + "' not applied: " + bad;
      return;
    }
    current_ = std::move(g);
    last_ = *m;
    have_params_ = true;
    ++params_applied_;
    params_error_.clear();
    applied_ = {m->calibration_id, m->source == kinematic_params_t::SOURCE_IDENTIFIED, m->model};
    if (params_handler_) params_handler_(applied_, current_);
  }

  static bool sameParameters(const kinematic_params_t& a, const kinematic_params_t& b) {
    for (int i = 0; i < kLegs; ++i) {
      for (int k = 0; k < 3; ++k)
        if (a.base_joints_mm[i][k] != b.base_joints_mm[i][k] || a.platform_joints_mm[i][k] != b.platform_joints_mm[i][k])
          return false;
      if (a.initial_offsets_mm[i] != b.initial_offsets_mm[i] || a.actuator_scale[i] != b.actuator_scale[i]) return false;
    }
    return true;
  }

  lcm::LCM& lcm_;
  Geometry nominal_, current_;
  Channels channels_;
  PoseHandler pose_handler_;
  ParamsHandler params_handler_;
  AbortHandler abort_handler_;
  std::string driving_for_;  ///< calibration id of the last request obeyed or refused; "" after its abort
  int aborts_ = 0;
  std::int64_t seq_ = 0;
  std::string message_;
  int obeyed_ = 0, refused_ = 0, params_applied_ = 0;
  std::string params_error_;
  bool have_params_ = false;
  kinematic_params_t last_;
  AppliedParams applied_;
};

}  // namespace stewart::kit
