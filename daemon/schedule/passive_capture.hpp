// Passive mode of the schedule ([D2]): the controller moves on its own; the
// daemon detects dwells (legs steady for T), captures K frames there, and
// matches each dwell to the nearest pose of the schedule (FK of the mean legs
// with the current parameters). When every pose of the schedule (validation
// poses included) has a sample, identification is started. Pure logic, like ScheduleRunner.
//   IDLE --start--> CAPTURING (watching for dwells) --(every pose, or identify now)--> IDENTIFYING
//   --(result)--> DONE | FAULT;  CAPTURING --abort--> ABORTED;  any but IDENTIFYING --reset--> IDLE
// The dwell detector's own phases (dwell found, moved away) are messages, not states.
#pragma once

#include "daemon/schedule/capture_mode.hpp"
#include "daemon/schedule/steady_window.hpp"
#include "kinematics/forward_kinematics.hpp"

namespace stewart::daemon {

struct PassiveOptions {
  double leg_steady_mm = 0.005;        ///< dwell: std. dev. of each leg over T ≤ this
  std::int64_t steady_us = 1000000;    ///< T
  double motion_mm = 0.05;             ///< the dwell ends when a leg moves further than this
  int capture_frames = 10;             ///< K
  double match_position_mm = 5.0;      ///< a dwell matches a schedule pose within these
  double match_orientation_rad = 0.5 * M_PI / 180.0;
  PoseAverageOptions averaging;
};

class PassiveCapture final : public CaptureMode {
 public:
  PassiveCapture(const Geometry& current, const Schedule& schedule, ScheduleSink& sink, PassiveOptions opt = {});

  void start(std::int64_t now) override { resume(now, {}, {}); }
  /// The samples taken before a restart count as done (a passive journal has no skipped poses).
  void resume(std::int64_t now, const std::vector<CapturedSample>& samples,
              const std::vector<std::pair<int, std::string>>& skipped) override;
  void abort(std::int64_t now, const std::string& why) override;
  void reset(std::int64_t now) override;
  void skip(std::int64_t) override {}  ///< no pose is requested, none can be skipped
  void identifyNow(std::int64_t now) override;
  void confirm(std::int64_t) override {}  ///< nothing waits: the controller moves on its own
  void identificationFinished(std::int64_t now, bool ok, const std::string& message) override;

  void onLegs(std::int64_t utime, const LegVector& q) override;
  void onPose(std::int64_t utime, const Pose& pose, const Mat6& covariance, bool valid,
              const std::string& reason = {}) override;
  void tick(std::int64_t) override {}

  ScheduleState state() const override { return state_; }
  /// A dwell is being captured.
  bool wantsPoses() const override { return state_ == ScheduleState::Capturing && phase_ == Phase::Capturing; }
  int index() const override { return -1; }
  const std::vector<CapturedSample>& samples() const override { return samples_; }
  const std::vector<std::string>& skipped() const override { return no_skips_; }
  bool drivesPlatform() const override { return false; }
  const char* name() const override { return "passive"; }
  int unmatchedDwells() const { return unmatched_; }
  int duplicateDwells() const { return duplicates_; }
  bool complete() const;

 private:
  enum class Phase { Watching, Capturing, Waiting };
  void finish(std::int64_t now);
  void identify(const std::string& why);

  const Geometry& geometry_;
  ScheduleSink& sink_;
  PassiveOptions opt_;
  std::vector<PoseTarget> targets_;
  std::vector<char> have_;
  Phase phase_ = Phase::Watching;
  SteadyWindow legs_;
  LegVector dwell_q_ = LegVector::Zero(), q_sum_ = LegVector::Zero();
  int q_n_ = 0;
  std::vector<Pose> poses_;
  std::vector<Mat6> covs_;
  std::vector<CapturedSample> samples_;
  int unmatched_ = 0, duplicates_ = 0;
  ScheduleState state_ = ScheduleState::Idle;
  const std::vector<std::string> no_skips_;
  FkWorkspace fk_;
};

}  // namespace stewart::daemon
