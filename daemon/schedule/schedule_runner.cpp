#include "daemon/schedule/schedule_runner.hpp"

#include "kinematics/forward_kinematics.hpp"
#include "kinematics/workspace.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace stewart::daemon {

namespace {
std::string secs(std::int64_t us) {
  std::ostringstream os;
  os << us / 1e6 << " s";
  return os.str();
}
}  // namespace

std::string poseRefusal(const Geometry& g, const SafetyEnvelope& env, const Pose& from, const Pose& to,
                        EnvelopeCheck* check) {
  const EnvelopeCheck c = checkEnvelope(env, from, to);
  if (check) *check = c;
  const WorkspaceCheck ws = checkWorkspace(g, to);
  if (!ws.ok()) return "outside the workspace: " + describe(g, ws);
  if (!c.ok()) return "refused by the safety envelope: " + c.reason;
  return {};
}

ScheduleRunner::ScheduleRunner(const Geometry& current, const Schedule& schedule, ScheduleSink& sink,
                               ScheduleOptions opt)
    : geometry_(current), sink_(sink), opt_(opt), targets_(scheduleTargets(current, schedule)), legs_(8192),
      poses_(1024) {
  capture_poses_.reserve(opt_.capture_frames);
  capture_covs_.reserve(opt_.capture_frames);
  samples_.reserve(targets_.size());
}

int ScheduleRunner::capturedCalibration() const {
  return static_cast<int>(std::count_if(samples_.begin(), samples_.end(), [](const auto& s) { return !s.validation; }));
}

void ScheduleRunner::enter(ScheduleState s, std::int64_t now, const std::string& msg) {
  state_ = s;
  entered_ = now;
  const bool has_pose = index_ < total() && inProgress(s);
  sink_.stateChanged(s, has_pose ? &targets_[index_] : nullptr, msg);
}

void ScheduleRunner::start(std::int64_t now) {
  if (state_ != ScheduleState::Idle) return;
  if (targets_.empty()) {
    enter(ScheduleState::Fault, now, "the schedule has no poses");
    return;
  }
  index_ = 0;
  samples_.clear();
  skipped_.clear();
  begin(now, false);
}

void ScheduleRunner::begin(std::int64_t now, bool resume_next) {
  if (opt_.measurement_timeout_us <= 0) {
    resume_next ? next(now) : requestCurrent(now);
    return;
  }
  hold_then_next_ = resume_next;
  last_invalid_.clear();
  enter(ScheduleState::WaitingMeasurement, now,
        "holding: no pose is requested before the measurement gives a valid pose (bb_T_ee, cameras, targets); at most " +
            secs(opt_.measurement_timeout_us));
}

void ScheduleRunner::endHold(std::int64_t now) {
  sink_.stateChanged(state_, nullptr, "the measurement gives valid poses: the schedule goes on");
  hold_then_next_ ? next(now) : requestCurrent(now);
}

void ScheduleRunner::resume(std::int64_t now, const std::vector<CapturedSample>& samples,
                            const std::vector<std::pair<int, std::string>>& skipped) {
  if (state_ != ScheduleState::Idle) return;
  if (samples.empty() && skipped.empty()) {
    start(now);
    return;
  }
  if (targets_.empty()) {
    enter(ScheduleState::Fault, now, "the schedule has no poses");
    return;
  }
  samples_ = samples;
  skipped_.clear();
  int last = -1;
  for (const auto& s : samples) last = std::max(last, s.index);
  for (const auto& [i, why] : skipped) {
    last = std::max(last, i);
    skipped_.push_back("pose " + std::to_string(i + 1) + ": " + why);
  }
  index_ = std::min(last, total() - 1);
  begin(now, true);
}

void ScheduleRunner::abort(std::int64_t now, const std::string& why) {
  if (state_ == ScheduleState::Idle || state_ == ScheduleState::Done || state_ == ScheduleState::Aborted) return;
  enter(ScheduleState::Aborted, now, why);
}

void ScheduleRunner::reset(std::int64_t now) {
  if (state_ == ScheduleState::Identifying) return;  // the identification thread owns the samples until it reports
  index_ = 0;
  samples_.clear();
  skipped_.clear();
  enter(ScheduleState::Idle, now, "reset");
}

void ScheduleRunner::skip(std::int64_t now) {
  if (state_ == ScheduleState::WaitingMeasurement) {
    sink_.stateChanged(state_, nullptr, "skip ignored: no pose is requested yet (holding for a valid measured pose)");
    return;
  }
  if (inProgress(state_)) skipCurrent(now, "skipped by command");
}

void ScheduleRunner::identifyNow(std::int64_t now) {
  if (state_ == ScheduleState::Identifying) return;
  if (capturedCalibration() < opt_.min_poses) {
    sink_.stateChanged(state_, nullptr,
                       "identify now refused: " + std::to_string(capturedCalibration()) + " calibration poses captured, " +
                           std::to_string(opt_.min_poses) + " needed");
    return;
  }
  enter(ScheduleState::Identifying, now, "identification requested with " + std::to_string(capturedCalibration()) +
                                              " calibration poses");
  sink_.startIdentification(samples_);
}

void ScheduleRunner::identificationFinished(std::int64_t now, bool ok, const std::string& message) {
  if (state_ != ScheduleState::Identifying) return;
  enter(ok ? ScheduleState::Done : ScheduleState::Fault, now, message);
}

Pose ScheduleRunner::platformPose() const {
  const Pose seed = index_ > 0 ? targets_[index_ - 1].pose : opt_.envelope.home;
  if (!have_legs_) return opt_.envelope.home;
  const FkResult fk = forwardKinematics(geometry_, last_q_, seed);
  return fk.ok() ? fk.pose : seed;
}

void ScheduleRunner::requestCurrent(std::int64_t now) {
  // [P1] the workspace and the safety envelope: a pose that fails is never requested (the recursion
  // through next() is bounded by the number of poses).
  EnvelopeCheck c;
  const std::string refused = poseRefusal(geometry_, opt_.envelope, platformPose(), targets_[index_].pose, &c);
  if (!refused.empty()) {
    skipCurrent(now, refused);
    return;
  }
  if (!opt_.confirm_each) {
    sendRequest(now);
    return;
  }
  std::ostringstream os;
  os.precision(3);
  os << "pose " << index_ + 1 << " of " << total() << " checked (step " << c.step_mm << " mm, "
     << c.step_rad * 180.0 / M_PI << " deg from where the platform is";
  if (c.move_time_s > 0) os << "; " << c.move_time_s << " s at the speed limit";
  os << "): waiting for CONTINUE (stewart-command continue)";
  enter(ScheduleState::WaitingConfirm, now, os.str());
}

void ScheduleRunner::confirm(std::int64_t now) {
  if (state_ != ScheduleState::WaitingConfirm) {
    sink_.stateChanged(state_, nullptr, std::string("CONTINUE ignored: nothing waits for it (") + toString(state_) + ")");
    return;
  }
  // The platform may have moved while the operator looked: the step is checked again.
  const std::string refused = poseRefusal(geometry_, opt_.envelope, platformPose(), targets_[index_].pose);
  if (!refused.empty()) {
    skipCurrent(now, refused);
    return;
  }
  sendRequest(now);
}

void ScheduleRunner::sendRequest(std::int64_t now) {
  PoseTarget& t = targets_[index_];
  t.max_speed_mm_s = opt_.envelope.max_speed_mm_s;
  t.max_angular_speed_rad_s = opt_.envelope.max_angular_speed_rad_s;
  enter(ScheduleState::Request, now, "pose " + std::to_string(index_ + 1) + " of " + std::to_string(total()));
  sink_.requestPose(t);
  requested_at_ = now;
  request_repeats_ = 0;
  q_at_request_ = last_q_;
  moved_since_request_ = false;
  enter(ScheduleState::Moving, now, "moving to pose " + std::to_string(index_ + 1));
}

void ScheduleRunner::repeatRequestIfLost(std::int64_t now) {
  if (opt_.request_repeat_us <= 0 || !have_legs_ || moved_since_request_ ||
      request_repeats_ >= opt_.max_request_repeats || now - requested_at_ < opt_.request_repeat_us)
    return;
  ++request_repeats_;
  requested_at_ = now;
  sink_.requestPose(targets_[index_]);
  sink_.stateChanged(state_, &targets_[index_],
                     "pose " + std::to_string(index_ + 1) + " requested again (" + std::to_string(request_repeats_) +
                         " of at most " + std::to_string(opt_.max_request_repeats) + "): no leg moved " +
                         secs(opt_.request_repeat_us) + " after the request — lost on the way, or refused (see the "
                         "controller's message)");
}

void ScheduleRunner::skipCurrent(std::int64_t now, const std::string& reason) {
  std::ostringstream os;
  os << "pose " << index_ + 1 << (targets_[index_].validation ? " (validation)" : "") << ": " << reason;
  skipped_.push_back(os.str());
  sink_.poseSkipped(targets_[index_], reason);
  next(now);
}

void ScheduleRunner::next(std::int64_t now) {
  ++index_;
  if (index_ < total()) {
    requestCurrent(now);
    return;
  }
  const int n = capturedCalibration();
  if (n < opt_.min_poses) {
    enter(ScheduleState::Fault, now,
          "schedule finished with " + std::to_string(n) + " calibration poses captured; at least " +
              std::to_string(opt_.min_poses) + " are needed for identification (" +
              std::to_string(skipped_.size()) + " skipped)");
    return;
  }
  enter(ScheduleState::Identifying, now, "schedule complete: " + std::to_string(n) + " calibration and " +
                                             std::to_string(samples_.size() - n) + " validation poses captured");
  sink_.startIdentification(samples_);
}

void ScheduleRunner::onLegs(std::int64_t utime, const LegVector& q) {
  if (!q.allFinite()) return;
  last_q_ = q;
  have_legs_ = true;
  legs_.push(utime, q);
  if (state_ == ScheduleState::Moving) {
    if (!moved_since_request_ && (q - q_at_request_).cwiseAbs().maxCoeff() > opt_.leg_tolerance_mm)
      moved_since_request_ = true;
    const double worst = (q - targets_[index_].q_expected).cwiseAbs().maxCoeff();
    if (worst <= opt_.leg_tolerance_mm) {
      legs_.clear();
      poses_.clear();
      legs_.push(utime, q);
      enter(ScheduleState::Settling, utime, "arrived at pose " + std::to_string(index_ + 1) + ", settling");
    }
  } else if (state_ == ScheduleState::Settling) {
    checkSettled(utime);
  } else if (state_ == ScheduleState::Capturing) {
    capture_q_sum_ += q;
    ++capture_q_n_;
  }
}

void ScheduleRunner::checkSettled(std::int64_t now) {
  const std::int64_t since = now - opt_.steady_us;
  if (now - entered_ < opt_.steady_us || !legs_.coversSince(since)) return;
  Vec6 dq, dp;
  legs_.spread(since, dq);
  if (dq.maxCoeff() > opt_.leg_steady_mm) return;
  if ((last_q_ - targets_[index_].q_expected).cwiseAbs().maxCoeff() > opt_.leg_tolerance_mm) return;
  if (poses_.spread(since, dp) < 2) return;  // need measured poses over the window too
  if (dp.head<3>().maxCoeff() > opt_.pose_steady_mm || dp.tail<3>().maxCoeff() > opt_.pose_steady_rad) return;
  capture_poses_.clear();
  capture_covs_.clear();
  capture_q_sum_.setZero();
  capture_q_n_ = 0;
  last_invalid_.clear();
  enter(ScheduleState::Capturing, now, "settled at pose " + std::to_string(index_ + 1) + ", capturing " +
                                           std::to_string(opt_.capture_frames) + " frames");
}

void ScheduleRunner::onPose(std::int64_t utime, const Pose& pose, const Mat6& cov, bool valid,
                            const std::string& reason) {
  if (!valid || !pose.allFinite()) {
    if (state_ == ScheduleState::Capturing || state_ == ScheduleState::WaitingMeasurement)
      last_invalid_ = reason.empty() ? "invalid pose" : reason;
    return;
  }
  if (state_ == ScheduleState::WaitingMeasurement) {
    endHold(utime);
    return;
  }
  poses_.push(utime, pose.vector());
  if (state_ == ScheduleState::Settling) {
    checkSettled(utime);
  } else if (state_ == ScheduleState::Capturing) {
    capture_poses_.push_back(pose);
    capture_covs_.push_back(cov);
    if (static_cast<int>(capture_poses_.size()) >= opt_.capture_frames) finishCapture(utime);
  }
}

void ScheduleRunner::finishCapture(std::int64_t now) {
  CapturedSample s;
  s.index = index_;
  s.validation = targets_[index_].validation;
  s.utime = now;
  s.q = capture_q_n_ ? LegVector(capture_q_sum_ / capture_q_n_) : last_q_;
  s.pose = averagePoses(capture_poses_, &capture_covs_, opt_.averaging);
  if (!s.pose.ok) {
    skipCurrent(now, "capture rejected: " + s.pose.reason);
    return;
  }
  samples_.push_back(s);
  sink_.sampleCaptured(samples_.back());
  next(now);
}

void ScheduleRunner::tick(std::int64_t now) {
  const std::int64_t dt = now - entered_;
  if (state_ == ScheduleState::WaitingMeasurement && dt > opt_.measurement_timeout_us) {
    enter(ScheduleState::Fault, now,
          "no valid pose measured within " + secs(opt_.measurement_timeout_us) + " of the start, nothing requested (" +
              (last_invalid_.empty() ? std::string("no measured pose received: are the cameras streaming?")
                                     : "last: " + last_invalid_) +
              ") — check the cameras, the targets in view and bb_T_ee (measurement.coded_targets), then reset and start");
  } else if (state_ == ScheduleState::Moving && dt <= opt_.move_timeout_us) {
    repeatRequestIfLost(now);
  } else if (state_ == ScheduleState::Moving) {  // not reached within the move timeout
    std::ostringstream os;
    os << "not reached within " << secs(opt_.move_timeout_us);
    if (have_legs_) {
      Eigen::Index i = 0;
      const double worst = (last_q_ - targets_[index_].q_expected).cwiseAbs().maxCoeff(&i);
      os << " (leg " << i + 1 << " is " << worst << " mm from the expected reading";
      if (request_repeats_ > 0) os << "; requested " << request_repeats_ + 1 << " times";
      os << ")";
    } else {
      os << " (no leg readings received)";
    }
    skipCurrent(now, os.str());
  } else if (state_ == ScheduleState::Settling && dt > opt_.settle_timeout_us) {
    skipCurrent(now, "did not settle within " + secs(opt_.settle_timeout_us) +
                         " (legs or measured pose not steady, or no valid pose measured)");
  } else if (state_ == ScheduleState::Capturing && dt > opt_.capture_timeout_us) {
    skipCurrent(now, "not measured: " + std::to_string(capture_poses_.size()) + " of " +
                         std::to_string(opt_.capture_frames) + " valid frames in " + secs(opt_.capture_timeout_us) +
                         (last_invalid_.empty() ? "" : " (last: " + last_invalid_ + ")"));
  }
}

}  // namespace stewart::daemon
