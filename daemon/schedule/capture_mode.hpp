// How the calibration loop collects the samples of a schedule ([D2]): one
// capture mode, either the active schedule (ScheduleRunner: the daemon requests
// every pose and waits until the platform is there) or passive capture
// (PassiveCapture: the controller moves on its own, the daemon takes the dwells).
// The loop holds one CaptureMode and sees only this interface; a mode reports
// what happened through its ScheduleSink. Pure logic: no LCM, no threads.
#pragma once

#include "kinematics/geometry.hpp"
#include "kinematics/pose_average.hpp"
#include "kinematics/schedule_io.hpp"

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace stewart::daemon {

/// WaitingConfirm ([P1] `--confirm-each`): the next pose is checked and waits for the operator's CONTINUE.
/// WaitingMeasurement ([E2]): after START (and --resume) nothing is requested until the measurement gives a
/// valid pose — bb_T_ee (Eq. 15) averaged, cameras streaming, targets in view — or its timeout faults the run.
enum class ScheduleState {
  Idle, Request, Moving, Settling, Capturing, Identifying, Done, Fault, Aborted, WaitingConfirm, WaitingMeasurement
};
const char* toString(ScheduleState s);
/// REQUEST, MOVING, SETTLING, CAPTURING, WAITING_CONFIRM or WAITING_MEASUREMENT: a schedule in progress.
bool inProgress(ScheduleState s);
/// REQUEST, MOVING, SETTLING or CAPTURING: the platform is being driven (the watchdog watches).
bool driving(ScheduleState s);

/// One pose of the schedule as requested.
struct PoseTarget {
  int index = 0;           ///< 0-based over calibration then validation poses
  int total = 0;
  bool validation = false;
  Pose pose;
  LegVector q_expected = LegVector::Zero();  ///< IK with the current parameters
  double max_speed_mm_s = 0;                 ///< the safety envelope's speed limits for the controller (0: none)
  double max_angular_speed_rad_s = 0;
};

/// One captured sample: the legs and the averaged measured pose at a dwell.
struct CapturedSample {
  int index = 0;
  bool validation = false;
  std::int64_t utime = 0;   ///< end of the capture
  LegVector q = LegVector::Zero();  ///< mean leg readings during the capture
  PoseAverage pose;
};

/// The schedule's poses as targets (calibration then validation), with the
/// leg readings expected from `current` (IK, Eq. 1).
std::vector<PoseTarget> scheduleTargets(const Geometry& current, const Schedule& schedule);

/// What a capture mode reports (the calibration loop: messages, journal, identification job).
class ScheduleSink {
 public:
  virtual ~ScheduleSink() = default;
  virtual void requestPose(const PoseTarget& target) = 0;
  virtual void stateChanged(ScheduleState state, const PoseTarget* current, const std::string& message) = 0;
  virtual void sampleCaptured(const CapturedSample& sample) = 0;
  virtual void poseSkipped(const PoseTarget& target, const std::string& reason) = 0;
  /// Every sample is in: identify from them; the result comes back as identificationFinished().
  virtual void startIdentification(const std::vector<CapturedSample>& samples) = 0;
};

class CaptureMode {
 public:
  virtual ~CaptureMode() = default;

  // Commands (`now`: the loop's clock, µs).
  virtual void start(std::int64_t now) = 0;
  /// Continues after a restart with the journaled samples and skipped poses (`stewart-calibd --resume`).
  virtual void resume(std::int64_t now, const std::vector<CapturedSample>& samples,
                      const std::vector<std::pair<int, std::string>>& skipped) = 0;
  virtual void abort(std::int64_t now, const std::string& why) = 0;
  virtual void reset(std::int64_t now) = 0;
  virtual void skip(std::int64_t now) = 0;
  virtual void identifyNow(std::int64_t now) = 0;
  /// The operator's CONTINUE: the pose waiting in WAITING_CONFIRM is requested (`--confirm-each`).
  virtual void confirm(std::int64_t now) = 0;
  /// The event that ends IDENTIFYING: the result was accepted (`ok`) or not.
  virtual void identificationFinished(std::int64_t now, bool ok, const std::string& message) = 0;

  // Data.
  virtual void onLegs(std::int64_t utime, const LegVector& q) = 0;
  virtual void onPose(std::int64_t utime, const Pose& pose, const Mat6& covariance, bool valid,
                      const std::string& reason) = 0;
  /// Timeouts; call at least a few times per second.
  virtual void tick(std::int64_t now) = 0;

  virtual ScheduleState state() const = 0;
  /// Whether measured poses matter now; poses given at other times change nothing (replay measures only these).
  virtual bool wantsPoses() const = 0;
  /// The pose being driven to (0-based), or -1.
  virtual int index() const = 0;
  virtual const std::vector<CapturedSample>& samples() const = 0;
  /// "pose N: why" of every skipped pose.
  virtual const std::vector<std::string>& skipped() const = 0;
  /// The mode requests poses (active): another daemon doing the same is a conflict.
  virtual bool drivesPlatform() const = 0;
  virtual const char* name() const = 0;  ///< "active" or "passive" (report.json, status)
};

}  // namespace stewart::daemon
