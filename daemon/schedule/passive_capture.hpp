// Passive mode of the schedule ([D2]): the controller moves on its own; the
// daemon detects dwells (legs steady for T), captures K frames there, and
// matches each dwell to the nearest pose of the schedule (FK of the mean legs
// with the current parameters). When every pose of the schedule (validation
// poses included) has a sample, identification is started. Pure logic, like ScheduleRunner.
#pragma once

#include "daemon/schedule/schedule_runner.hpp"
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

class PassiveCapture {
 public:
  PassiveCapture(const Geometry& current, const Schedule& schedule, ScheduleSink& sink, PassiveOptions opt = {});

  void onLegs(std::int64_t utime, const LegVector& q);
  void onPose(std::int64_t utime, const Pose& pose, const Mat6& covariance, bool valid);

  const std::vector<CapturedSample>& samples() const { return samples_; }
  int unmatchedDwells() const { return unmatched_; }
  int duplicateDwells() const { return duplicates_; }
  bool complete() const;
  /// Whether measured poses matter now (a dwell is being captured).
  bool wantsPoses() const { return phase_ == Phase::Capturing; }
  /// Samples taken before a restart (their schedule poses count as done).
  void preload(const std::vector<CapturedSample>& samples);

 private:
  enum class Phase { Watching, Capturing, Waiting };
  void finish(std::int64_t now);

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
  bool identification_started_ = false;
  FkWorkspace fk_;
};

}  // namespace stewart::daemon
