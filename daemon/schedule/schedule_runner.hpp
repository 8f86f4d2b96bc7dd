// The schedule state machine of stewart-calibd ([D2], active mode), as pure
// logic: inputs are leg readings, measured poses, commands and the clock
// (µs; the messages' utime in replay), outputs go to a ScheduleSink. No LCM,
// no threads, no allocation per message after construction.
//
//   IDLE --start--> [WAITING_MEASUREMENT --(a valid measured pose)-->] REQUEST --(request sent)--> MOVING --(legs within tolerance of the request)-->
//   SETTLING --(legs and measured pose steady for T)--> CAPTURING --(K valid frames averaged)-->
//   REQUEST (next pose) … --(all poses)--> IDENTIFYING --(result)--> DONE | FAULT
//   any --abort--> ABORTED;  ABORTED/DONE/FAULT --reset--> IDLE
// [P1] Before each request the pose is checked against the safety envelope (distance and rotation
// from home; the step from where the platform is — forward kinematics of the last leg readings —
// to the pose): a pose that fails is never requested, it is skipped with the reason. With
// confirm_each the checked pose waits in WAITING_CONFIRM for the operator's CONTINUE.
// A pose that is not reached, does not settle or is not measured within its
// timeout is skipped with the reason; identification runs when at least
// min_poses calibration poses were captured.
#pragma once

#include "daemon/schedule/capture_mode.hpp"
#include "daemon/schedule/steady_window.hpp"
#include "kinematics/safety_envelope.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace stewart::daemon {

struct ScheduleOptions {
  double leg_tolerance_mm = 1.0;     ///< arrived: every |q_i − q_expected,i| ≤ this
  double leg_steady_mm = 0.005;      ///< steady: std. dev. of each leg over the window ≤ this
  double pose_steady_mm = 0.03;      ///< steady: std. dev. of the measured position over the window ≤ this
  double pose_steady_rad = 3e-4;     ///< steady: std. dev. of the measured angles over the window ≤ this
  std::int64_t steady_us = 500000;   ///< T: the steadiness window
  int capture_frames = 10;           ///< K: frames averaged into one sample
  std::int64_t move_timeout_us = 30000000;
  std::int64_t settle_timeout_us = 10000000;
  std::int64_t capture_timeout_us = 10000000;
  int min_poses = 7;                 ///< calibration poses needed for identification (§2)
  PoseAverageOptions averaging;
  SafetyEnvelope envelope;           ///< [P1] every pose is checked before it is requested
  bool confirm_each = false;         ///< [P1] wait for CONTINUE before every move
  /// [E2] > 0: after start (and resume) hold in WAITING_MEASUREMENT — nothing requested — until a valid pose is
  /// measured (the online bb_T_ee of Eq. 15 averaged, cameras streaming, targets in view), at most this long
  /// (then FAULT with the last reason); 0: the first pose is requested at once.
  std::int64_t measurement_timeout_us = 0;
  /// > 0: a request after which no leg has moved (by leg_tolerance_mm) within this is sent again — a pose
  /// request lost on a lossy link — at most max_request_repeats times; the move timeout still counts from the
  /// first. 0: never (and without leg readings the runner cannot tell, so it does not repeat).
  std::int64_t request_repeat_us = 2000000;
  int max_request_repeats = 3;
};

/// Why a move from `from` to `to` must not be requested — outside the workspace of `g` or of the
/// envelope — or "" (the runner and the dry run ask the same question). `check`: the envelope's figures.
std::string poseRefusal(const Geometry& g, const SafetyEnvelope& env, const Pose& from, const Pose& to,
                        EnvelopeCheck* check = nullptr);

class ScheduleRunner final : public CaptureMode {
 public:
  ScheduleRunner(const Geometry& current, const Schedule& schedule, ScheduleSink& sink, ScheduleOptions opt = {});

  // Commands.
  void start(std::int64_t now) override;
  void abort(std::int64_t now, const std::string& why = "abort command") override;
  void reset(std::int64_t now) override;
  void skip(std::int64_t now) override;
  void identifyNow(std::int64_t now) override;
  void confirm(std::int64_t now) override;
  void identificationFinished(std::int64_t now, bool ok, const std::string& message) override;
  /// Continues a schedule after a restart (`stewart-calibd --resume`): the
  /// journaled samples and skipped poses are taken as they were, and the run
  /// goes on exactly as it did after the last of them (at `now`, that entry's
  /// utime): with the next pose, or identification when none is left.
  void resume(std::int64_t now, const std::vector<CapturedSample>& samples,
              const std::vector<std::pair<int, std::string>>& skipped) override;

  // Data.
  void onLegs(std::int64_t utime, const LegVector& q) override;
  void onPose(std::int64_t utime, const Pose& pose, const Mat6& covariance, bool valid,
              const std::string& reason = {}) override;
  void tick(std::int64_t now) override;

  ScheduleState state() const override { return state_; }
  /// SETTLING and CAPTURING.
  bool wantsPoses() const override {
    return state_ == ScheduleState::Settling || state_ == ScheduleState::Capturing ||
           state_ == ScheduleState::WaitingMeasurement;
  }
  const std::vector<PoseTarget>& targets() const { return targets_; }
  int index() const override { return inProgress(state_) ? index_ : -1; }
  int total() const { return static_cast<int>(targets_.size()); }
  const std::vector<CapturedSample>& samples() const override { return samples_; }
  int capturedCalibration() const;
  const std::vector<std::string>& skipped() const override { return skipped_; }
  bool drivesPlatform() const override { return true; }
  const char* name() const override { return "active"; }

 private:
  void enter(ScheduleState s, std::int64_t now, const std::string& msg);
  /// Start or resume: hold for the measurement first when measurement_timeout_us > 0.
  void begin(std::int64_t now, bool resume_next);
  void endHold(std::int64_t now);
  void requestCurrent(std::int64_t now);
  /// Where the platform is: forward kinematics of the last leg readings; home before any.
  Pose platformPose() const;
  void sendRequest(std::int64_t now);
  void repeatRequestIfLost(std::int64_t now);  ///< the request again when no leg moved after it (a lost message)
  void skipCurrent(std::int64_t now, const std::string& reason);
  void next(std::int64_t now);
  void finishCapture(std::int64_t now);
  void checkSettled(std::int64_t now);

  Geometry geometry_;  ///< the parameters the schedule's q_expected came from (forward kinematics)
  ScheduleSink& sink_;
  ScheduleOptions opt_;
  std::vector<PoseTarget> targets_;
  ScheduleState state_ = ScheduleState::Idle;
  int index_ = 0;
  std::int64_t entered_ = 0;
  LegVector last_q_ = LegVector::Zero();
  bool have_legs_ = false;
  // The current request: when it was (last) sent, how often repeated, the legs then and whether they moved since.
  std::int64_t requested_at_ = 0;
  int request_repeats_ = 0;
  LegVector q_at_request_ = LegVector::Zero();
  bool moved_since_request_ = false;
  SteadyWindow legs_, poses_;
  std::vector<Pose> capture_poses_;
  std::vector<Mat6> capture_covs_;
  LegVector capture_q_sum_ = LegVector::Zero();
  int capture_q_n_ = 0;
  std::string last_invalid_;
  bool hold_then_next_ = false;  ///< the hold ends with next() (a resumed run), else with the current pose
  std::vector<CapturedSample> samples_;
  std::vector<std::string> skipped_;
};

}  // namespace stewart::daemon
