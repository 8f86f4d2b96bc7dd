#include "daemon/schedule/passive_capture.hpp"

#include <limits>
#include <string>

namespace stewart::daemon {

PassiveCapture::PassiveCapture(const Geometry& current, const Schedule& schedule, ScheduleSink& sink,
                               PassiveOptions opt)
    : geometry_(current), sink_(sink), opt_(opt), targets_(scheduleTargets(current, schedule)), legs_(8192) {
  have_.assign(targets_.size(), 0);
  poses_.reserve(opt_.capture_frames);
  covs_.reserve(opt_.capture_frames);
}

bool PassiveCapture::complete() const {
  // Every pose of the schedule, the validation poses too (they judge the result, Table 4);
  // IDENTIFY_NOW starts identification earlier.
  for (std::size_t k = 0; k < targets_.size(); ++k)
    if (!have_[k]) return false;
  return !targets_.empty();
}

void PassiveCapture::resume(std::int64_t, const std::vector<CapturedSample>& samples,
                            const std::vector<std::pair<int, std::string>>&) {
  if (state_ == ScheduleState::Identifying) return;  // the job owns the samples until it reports
  for (const CapturedSample& s : samples) {
    if (s.index < 0 || s.index >= static_cast<int>(targets_.size()) || have_[static_cast<std::size_t>(s.index)]) continue;
    have_[static_cast<std::size_t>(s.index)] = 1;
    samples_.push_back(s);
  }
  state_ = ScheduleState::Capturing;
  sink_.stateChanged(state_, nullptr, "passive mode: watching for dwells of the platform");
}

void PassiveCapture::abort(std::int64_t, const std::string& why) {
  if (state_ != ScheduleState::Capturing) return;
  state_ = ScheduleState::Aborted;
  sink_.stateChanged(state_, nullptr, why);
}

void PassiveCapture::reset(std::int64_t) {
  if (state_ == ScheduleState::Identifying) return;
  state_ = ScheduleState::Idle;
  sink_.stateChanged(state_, nullptr, "reset");
}

void PassiveCapture::identifyNow(std::int64_t) {
  if (state_ == ScheduleState::Identifying) return;
  identify("passive: identification requested with " + std::to_string(samples_.size()) + " poses");
}

void PassiveCapture::identify(const std::string& why) {
  state_ = ScheduleState::Identifying;
  sink_.stateChanged(state_, nullptr, why);
  sink_.startIdentification(samples_);
}

void PassiveCapture::identificationFinished(std::int64_t, bool ok, const std::string& message) {
  if (state_ != ScheduleState::Identifying) return;
  state_ = ok ? ScheduleState::Done : ScheduleState::Fault;
  sink_.stateChanged(state_, nullptr, message);
}

void PassiveCapture::onLegs(std::int64_t t, const LegVector& q) {
  if (state_ != ScheduleState::Capturing || !q.allFinite()) return;
  legs_.push(t, q);
  switch (phase_) {
    case Phase::Watching: {
      Vec6 sd;
      if (!legs_.coversSince(t - opt_.steady_us) || legs_.spread(t - opt_.steady_us, sd) < 2) return;
      if (sd.maxCoeff() > opt_.leg_steady_mm) return;
      dwell_q_ = q;
      q_sum_.setZero();
      q_n_ = 0;
      poses_.clear();
      covs_.clear();
      phase_ = Phase::Capturing;
      sink_.stateChanged(ScheduleState::Capturing, nullptr, "passive: dwell detected, capturing");
      break;
    }
    case Phase::Capturing:
      if ((q - dwell_q_).cwiseAbs().maxCoeff() > opt_.motion_mm) {
        phase_ = Phase::Watching;  // moved away before K frames: not a dwell after all
        legs_.clear();
        sink_.stateChanged(ScheduleState::Moving, nullptr, "passive: platform moved during the capture; dropped");
        return;
      }
      q_sum_ += q;
      ++q_n_;
      break;
    case Phase::Waiting:
      if ((q - dwell_q_).cwiseAbs().maxCoeff() > opt_.motion_mm) {
        phase_ = Phase::Watching;
        legs_.clear();
        sink_.stateChanged(ScheduleState::Moving, nullptr, "passive: platform moving");
      }
      break;
  }
}

void PassiveCapture::onPose(std::int64_t t, const Pose& pose, const Mat6& cov, bool valid, const std::string&) {
  if (state_ != ScheduleState::Capturing || phase_ != Phase::Capturing || !valid || !pose.allFinite()) return;
  poses_.push_back(pose);
  covs_.push_back(cov);
  if (static_cast<int>(poses_.size()) >= opt_.capture_frames) finish(t);
}

void PassiveCapture::finish(std::int64_t now) {
  phase_ = Phase::Waiting;
  CapturedSample s;
  s.utime = now;
  s.q = q_n_ ? LegVector(q_sum_ / q_n_) : dwell_q_;
  s.pose = averagePoses(poses_, &covs_, opt_.averaging);
  if (!s.pose.ok) {
    sink_.stateChanged(ScheduleState::Capturing, nullptr, "passive: capture rejected: " + s.pose.reason);
    return;
  }
  // Where the legs say the platform is, by the current parameters; nearest schedule pose.
  const FkResult fk = forwardKinematics(geometry_, s.q, s.pose.mean, fk_);
  const Pose where = fk.ok() ? fk.pose : s.pose.mean;
  int best = -1;
  double best_d = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < targets_.size(); ++k) {
    const Vec6 d = poseDifference(where, targets_[k].pose);
    const double dp = d.head<3>().norm(), da = d.tail<3>().norm();
    if (dp > opt_.match_position_mm || da > opt_.match_orientation_rad) continue;
    const double score = dp / opt_.match_position_mm + da / opt_.match_orientation_rad;
    if (score < best_d) {
      best_d = score;
      best = static_cast<int>(k);
    }
  }
  if (best < 0) {
    ++unmatched_;
    sink_.stateChanged(ScheduleState::Capturing, nullptr, "passive: dwell matches no schedule pose; not used");
    return;
  }
  if (have_[best]) {
    ++duplicates_;
    sink_.stateChanged(ScheduleState::Capturing, &targets_[best],
                       "passive: pose " + std::to_string(best + 1) + " already captured; dwell not used");
    return;
  }
  have_[best] = 1;
  s.index = best;
  s.validation = targets_[best].validation;
  samples_.push_back(s);
  sink_.sampleCaptured(samples_.back());
  if (complete()) identify("passive: every pose of the schedule captured");
}

}  // namespace stewart::daemon
