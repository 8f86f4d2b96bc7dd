#include "daemon/calibration_loop.hpp"

#include "daemon/calibration/session_files.hpp"
#include "kinematics/schedule_io.hpp"

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>
#include <stewart/command_t.hpp>
#include <stewart/pose_request_t.hpp>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>

namespace stewart::daemon {

namespace {

using Status = stewart::schedule_status_t;

std::int8_t wireState(ScheduleState s) {
  switch (s) {
    case ScheduleState::Idle: return Status::STATE_IDLE;
    case ScheduleState::Request: return Status::STATE_REQUEST;
    case ScheduleState::Moving: return Status::STATE_MOVING;
    case ScheduleState::Settling: return Status::STATE_SETTLING;
    case ScheduleState::Capturing: return Status::STATE_CAPTURING;
    case ScheduleState::Identifying: return Status::STATE_IDENTIFYING;
    case ScheduleState::Done: return Status::STATE_DONE;
    case ScheduleState::Fault: return Status::STATE_FAULT;
    case ScheduleState::Aborted: return Status::STATE_ABORTED;
  }
  return Status::STATE_FAULT;
}

/// FNV-1a 64: a stable fingerprint of the schedule for the journal header.
std::string fingerprint(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (const unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char buf[24];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace

std::string calibrationIdFor(std::int64_t utime) {
  const std::time_t t = static_cast<std::time_t>(utime / 1000000);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "cal-%Y%m%dT%H%M%SZ", &tm);
  return buf;
}

CalibrationLoop::CalibrationLoop(CalibrationSetup setup, MessageOut& out) : setup_(std::move(setup)), out_(out) {
  calibration_id_ = std::filesystem::path(setup_.session_dir).filename().string();
  if (setup_.config.passive)
    passive_ = std::make_unique<PassiveCapture>(setup_.current, setup_.schedule, *this, setup_.config.passive_options);
  else
    runner_ = std::make_unique<ScheduleRunner>(setup_.current, setup_.schedule, *this, setup_.config.schedule);
  start_pending_ = setup_.config.autostart;
  setParams(setup_.current, setup_.params_identified, nullptr);
}

CalibrationLoop::~CalibrationLoop() {
  if (worker_.joinable()) worker_.join();
  if (journal_.pending() > 0 && !journal_.flush().empty())
    spdlog::error("stopping with {} journal entries not written ({}): a --resume will measure those poses again",
                  journal_.pending(), journal_error_);
}

std::string CalibrationLoop::open() {
  // Waiting for a START command: the session directory is made when the schedule starts
  // (an idle daemon leaves no traces); started at once or resuming: now, so errors stop the start-up.
  if (!start_pending_ && !setup_.resume) {
    journal_deferred_ = true;
    return {};
  }
  return openJournal();
}

std::string CalibrationLoop::openJournal() {
  journal_deferred_ = false;
  std::string err = makeDirectories(setup_.session_dir);
  if (!err.empty()) return err + " — choose another session directory (--session / calibration.session_root)";
  err = lock_.acquire(setup_.session_dir);
  if (!err.empty()) return err;
  JournalHeader h;
  h.session = fingerprint(scheduleToYaml(setup_.schedule));
  h.platform = setup_.current.name;
  h.poses = static_cast<int>(setup_.schedule.calibration.size() + setup_.schedule.validation.size());
  std::vector<std::string> warnings;
  const std::string path = setup_.session_dir + "/journal.jsonl";
  err = journal_.open(path, h, loaded_, warnings, &loaded_skips_);
  for (const auto& w : warnings) spdlog::warn("{}", w);
  if (!err.empty()) return err;
  if (!setup_.resume && (!loaded_.empty() || !loaded_skips_.empty()))
    return path + " already holds " + std::to_string(loaded_.size()) + " samples and " +
           std::to_string(loaded_skips_.size()) + " skipped poses: continue it with --resume " + setup_.session_dir + " or use another session directory";
  for (const auto& x : loaded_) resume_after_ = std::max(resume_after_, x.utime);
  for (const auto& k : loaded_skips_) resume_after_ = std::max(resume_after_, k.utime);
  if (setup_.resume)
    spdlog::info("resuming {}: {} samples and {} skipped poses in the journal", path, loaded_.size(),
                 loaded_skips_.size());
  return {};
}

ScheduleState CalibrationLoop::state() const { return runner_ ? runner_->state() : passive_state_; }

bool CalibrationLoop::finished() const {
  const ScheduleState s = state();
  return (s == ScheduleState::Done || s == ScheduleState::Fault || s == ScheduleState::Aborted) && !identifying_.load();
}

const std::vector<CapturedSample>& CalibrationLoop::samples() const {
  return runner_ ? runner_->samples() : passive_->samples();
}

void CalibrationLoop::advanceClock(std::int64_t t) {
  if (!have_clock_ || t > now_) now_ = t;
  if (!have_clock_) next_status_ = now_;
  have_clock_ = true;
}

void CalibrationLoop::maybeStart() {
  if (!start_pending_) return;
  if (runner_ && foreign_seen_ >= 0 && now_ - foreign_seen_ < kForeignDriverHold_us) {
    start_pending_ = false;
    publishStatus("start refused: another stewart-calibd (session " + foreign_driver_ + ") was driving the platform " +
                  std::to_string((now_ - foreign_seen_) / 1000) + " ms ago — stop it, then START again");
    return;
  }
  start_pending_ = false;
  if (journal_deferred_) {
    const std::string err = openJournal();
    if (!err.empty()) {
      spdlog::error("cannot start the schedule: {}", err);
      publishStatus("cannot start the schedule: " + err);
      journal_deferred_ = true;
      return;
    }
  }
  const std::int64_t last = resume_after_;
  if (passive_) {
    passive_->preload(loaded_);
    passive_state_ = ScheduleState::Capturing;
    schedule_start_ = now_;
    publishStatus("passive mode: watching for dwells of the platform");
    return;
  }
  if (last >= 0) {
    // Replay of the same input continues right after the journal's last entry:
    // resume at that time so that every later transition happens as it did.
    const std::int64_t at = now_ - last < 1'000'000 ? last : now_;
    std::vector<std::pair<int, std::string>> skips;
    for (const auto& k : loaded_skips_) skips.emplace_back(k.index, k.reason);
    schedule_start_ = at;
    runner_->resume(at, loaded_, skips);
  } else {
    schedule_start_ = now_;
    runner_->start(now_);
  }
}

bool CalibrationLoop::onFrameLegs(const FrameRecord& r) {
  advanceClock(r.utime);
  ++counters_.frames;
  if (r.dropped) {
    ++counters_.frames_dropped;
    return false;
  }
  if (start_pending_ && resume_after_ >= 0 && r.utime <= resume_after_)
    return false;  // replay of the input the journal already holds
  maybeStart();
  if (r.legs_status == LegLookupStatus::Unavailable) {
    ++counters_.frames_without_legs;
  } else if (runner_) {
    runner_->onLegs(r.utime, r.q);
  } else if (passive_state_ == ScheduleState::Capturing) {
    passive_->onLegs(r.utime, r.q);
  }
  if (runner_) return runner_->wantsPoses();
  return passive_state_ == ScheduleState::Capturing && passive_->wantsPoses();
}

void CalibrationLoop::onFramePose(const FrameRecord& r) {
  if (!r.valid) ++counters_.frames_invalid;  // among the pairs the schedule needed (as in replay)
  if (runner_) runner_->onPose(r.utime, r.pose, r.covariance, r.valid, r.reason);
  else passive_->onPose(r.utime, r.pose, r.covariance, r.valid);
}

void CalibrationLoop::onFrame(const FrameRecord& r) {
  if (onFrameLegs(r)) onFramePose(r);
  tick(r.utime);
}

void CalibrationLoop::onForeignPoseRequest(const std::string& other_id, std::int64_t now) {
  ++counters_.foreign_pose_requests;
  const bool first = foreign_driver_ != other_id;
  foreign_driver_ = other_id;
  if (now >= 0) advanceClock(now);
  foreign_seen_ = now_;
  const std::string why = "another stewart-calibd (session " + other_id + ") drives the platform (its pose requests / "
                          "schedule status on " + setup_.channels.pose_request + ", " + setup_.channels.schedule_status +
                          "): two daemons must not drive one platform — stop one of them";
  if (first) spdlog::error("{}", why);
  if (runner_) {
    const ScheduleState st = runner_->state();
    if (st != ScheduleState::Idle && st != ScheduleState::Done && st != ScheduleState::Fault &&
        st != ScheduleState::Aborted)
      runner_->abort(now_, why + " (then --resume this session)");
  }
  if (first) publishStatus(why);
}

void CalibrationLoop::onCommand(std::int8_t command, const std::string& argument, const std::string& sender,
                                std::int64_t now) {
  ++counters_.commands;
  using C = stewart::command_t;
  const std::string who = sender.empty() ? "unknown sender" : sender;
  spdlog::info("command {} from {}{}", static_cast<int>(command), who, argument.empty() ? "" : " (" + argument + ")");
  if (now < 0 && !have_clock_) {
    // No stereo pair yet, so no clock: a START waits for the first pair; nothing else applies in IDLE.
    if (command == C::COMMAND_START) start_pending_ = true;
    publishStatus(command == C::COMMAND_START ? "start requested by " + who + ": waiting for the first stereo pair"
                                              : "command " + std::to_string(command) + " from " + who +
                                                    " ignored: no stereo pair received yet");
    return;
  }
  advanceClock(now);
  switch (command) {
    case C::COMMAND_START:
      start_pending_ = true;
      maybeStart();
      break;
    case C::COMMAND_ABORT:
      if (runner_) runner_->abort(now_, argument.empty() ? "abort command from " + who : argument);
      else if (passive_state_ == ScheduleState::Capturing) {
        passive_state_ = ScheduleState::Aborted;
        publishStatus("aborted by " + who);
      }
      break;
    case C::COMMAND_RESET:
      if (identifying_.load()) {
        publishStatus("reset refused: identification is running");
        break;
      }
      if (runner_) runner_->reset(now_);
      else {
        passive_state_ = ScheduleState::Idle;
        publishStatus("reset");
      }
      break;
    case C::COMMAND_IDENTIFY_NOW:
      if (runner_) runner_->identifyNow(now_);
      else if (!identifying_.load()) {
        passive_state_ = ScheduleState::Identifying;
        startIdentification(passive_->samples());
      }
      break;
    case C::COMMAND_SKIP_POSE:
      if (runner_) runner_->skip(now_);
      break;
    default:
      publishStatus("unknown command " + std::to_string(command) + " from " + who + " ignored");
  }
}

void CalibrationLoop::tick(std::int64_t now) {
  advanceClock(now);
  collectIdentification(setup_.synchronous_identification);
  if (runner_) runner_->tick(now_);
  if (now_ >= next_status_) {
    retryJournal();
    publishStatus(journal_.pending() ? "journal: " + journal_error_ : std::string());
    publishParams();
    while (next_status_ <= now_) next_status_ += setup_.status_period_us;
  }
}

void CalibrationLoop::heartbeat(std::int64_t wall_now) {
  if (have_clock_ || wall_now < next_heartbeat_) return;
  next_heartbeat_ = wall_now + setup_.status_period_us;
  heartbeat_utime_ = wall_now;
  publishStatus({});
  publishParams();
}

void CalibrationLoop::finishIdentification() { collectIdentification(true); }

// --- ScheduleSink ------------------------------------------------------------

void CalibrationLoop::requestPose(const PoseTarget& t) {
  stewart::pose_request_t m;
  m.utime = now_;
  m.calibration_id = calibration_id_;
  m.index = t.index;
  m.total = t.total;
  m.validation = t.validation;
  for (int k = 0; k < 3; ++k) {
    m.t_mm[k] = t.pose.t(k);
    m.angles_rad[k] = t.pose.angles(k);
  }
  for (int i = 0; i < kLegs; ++i) m.q_expected_mm[i] = t.q_expected(i);
  m.leg_tolerance_mm = setup_.config.schedule.leg_tolerance_mm;
  out_.send(setup_.channels.pose_request, m, now_);
}

void CalibrationLoop::stateChanged(ScheduleState s, const PoseTarget* current, const std::string& message) {
  // Passive mode: the loop runs (CAPTURING = watching for dwells) until identification; the dwell
  // detector's own phases (dwell found, moved away) are messages, not states of the loop.
  if (passive_ && s == ScheduleState::Identifying) passive_state_ = s;
  current_index_ = current ? current->index : -1;
  if (s == ScheduleState::Identifying && identification_start_ < 0) identification_start_ = now_;
  spdlog::info("schedule {}: {}", toString(s), message);
  publishStatus(message);
}

void CalibrationLoop::journalFailed(const std::string& err) {
  journal_error_ = err;
  spdlog::error("{} — free space on the disk of {}; the entries are retried every status period and lost only if "
                "the daemon stops before", err, setup_.session_dir);
  publishStatus("journal: " + err);
}

void CalibrationLoop::retryJournal() {
  if (journal_.pending() == 0) return;
  const std::size_t n = journal_.pending();
  const std::string err = journal_.flush();
  if (!err.empty()) {
    journal_error_ = err;
    return;
  }
  spdlog::info("journal: {} kept entries written after the disk error ({})", n, journal_error_);
  publishStatus("journal: " + std::to_string(n) + " kept entries written; the disk has room again");
  journal_error_.clear();
}

void CalibrationLoop::sampleCaptured(const CapturedSample& s) {
  const std::string err = journal_.append(s);
  if (!err.empty()) journalFailed(err);
  spdlog::info("pose {} captured: {} frames used, {} rejected", s.index + 1, s.pose.used, s.pose.rejected);
}

void CalibrationLoop::poseSkipped(const PoseTarget& t, const std::string& reason) {
  ++skipped_;
  SkipRecord k;
  k.index = t.index;
  k.utime = now_;
  k.reason = reason;
  const std::string err = journal_.appendSkip(k);
  if (!err.empty()) journalFailed(err);
  spdlog::warn("pose {} skipped: {}", t.index + 1, reason);
}

void CalibrationLoop::startIdentification(const std::vector<CapturedSample>& samples) {
  if (identifying_.exchange(true)) return;
  if (worker_.joinable()) worker_.join();
  if (identification_start_ < 0) identification_start_ = now_;
  identification_samples_ = samples;
  const auto job = [this] {
    const auto t0 = std::chrono::steady_clock::now();
    CalibrationOptions o = setup_.config.identification;
    o.expected_validation = static_cast<int>(setup_.schedule.validation.size());
    CalibrationResult r;
    try {  // never std::terminate from this thread: a failure is a result that is not accepted
      if (setup_.fault_injector) setup_.fault_injector("identification");
      r = runCalibration(setup_.current, identification_samples_, o);
    } catch (const std::exception& e) {
      r = CalibrationResult{};
      r.reason = std::string("identification failed with an internal error: ") + e.what() +
                 " — the samples are in the journal; report this, then IDENTIFY_NOW or --resume";
      spdlog::error("{}", r.reason);
    }
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::lock_guard<std::mutex> lock(result_mutex_);
    pending_result_ = std::move(r);
    pending_wall_s_ = s;
  };
  if (setup_.synchronous_identification) job();
  else worker_ = std::thread(job);
}

void CalibrationLoop::collectIdentification(bool wait) {
  if (!identifying_.load()) return;
  if (wait && worker_.joinable()) worker_.join();
  std::optional<CalibrationResult> r;
  {
    std::lock_guard<std::mutex> lock(result_mutex_);
    if (!pending_result_) return;
    r = std::move(pending_result_);
    pending_result_.reset();
    identification_wall_s_ = pending_wall_s_;
  }
  if (worker_.joinable()) worker_.join();
  identification_end_ = now_;
  result_ = std::move(r);
  SessionFiles written;
  const std::string err = writeSessionFiles(setup_.session_dir, calibration_id_, setup_.current, *result_,
                                            identification_samples_, &written, reportExtra());
  std::string msg = (result_->accepted ? "parameters identified: " : "parameters NOT accepted: ") + result_->reason;
  if (!err.empty()) {
    msg += "; writing the session files failed: " + err;
    spdlog::error("{}", err);
  }
  if (result_->accepted) {
    setParams(result_->summary.identified, true, &*result_);
    spdlog::info("identified geometry written to {}", written.geometry);
  }
  identifying_.store(false);
  if (runner_) {
    runner_->identificationFinished(now_, result_->accepted, msg);
  } else {
    passive_state_ = result_->accepted ? ScheduleState::Done : ScheduleState::Fault;
    publishStatus(msg);
  }
  if (result_->accepted) publishParams();
}

std::string CalibrationLoop::reportExtra() const {
  const double schedule_s =
      schedule_start_ >= 0 && identification_start_ >= 0 ? (identification_start_ - schedule_start_) * 1e-6 : 0.0;
  const nlohmann::json j{{"session_dir", setup_.session_dir},
                         {"schedule_file", setup_.schedule_path},
                         {"parameters_from", setup_.params_source},
                         {"mode", passive_ ? "passive" : "active"},
                         {"schedule_s", schedule_s},
                         {"identification_s", identification_wall_s_},
                         {"frames", counters_.frames},
                         {"frames_dropped", counters_.frames_dropped},
                         {"frames_invalid", counters_.frames_invalid},
                         {"frames_without_legs", counters_.frames_without_legs},
                         {"poses_skipped", runner_ ? static_cast<int>(runner_->skipped().size()) : 0},
                         {"skipped", runner_ ? runner_->skipped() : std::vector<std::string>{}}};
  return j.dump();
}

void CalibrationLoop::publishStatus(const std::string& message) {
  if (!message.empty()) last_message_ = message;
  Status m;
  m.utime = messageUtime();
  m.calibration_id = calibration_id_;
  const ScheduleState s = state();
  m.state = wireState(s);
  m.state_name = toString(s);
  m.passive = passive_ != nullptr;
  m.index = runner_ && s != ScheduleState::Idle && s != ScheduleState::Done && s != ScheduleState::Identifying &&
                    s != ScheduleState::Fault && s != ScheduleState::Aborted
                ? runner_->index()
                : -1;
  m.total = static_cast<std::int32_t>(setup_.schedule.calibration.size() + setup_.schedule.validation.size());
  int cal = 0, val = 0;
  for (const auto& c : samples()) (c.validation ? val : cal)++;
  m.captured_calibration = cal;
  m.captured_validation = val;
  m.skipped = runner_ ? static_cast<std::int32_t>(runner_->skipped().size()) : 0;
  m.message = message.empty() ? last_message_ : message;
  out_.send(setup_.channels.schedule_status, m, m.utime);
}

void CalibrationLoop::setParams(const Geometry& g, bool identified, const CalibrationResult* r) {
  stewart::kinematic_params_t& p = params_;
  p = stewart::kinematic_params_t{};
  p.calibration_id = identified ? (r ? calibration_id_ : setup_.params_source) : "";
  p.source = identified ? stewart::kinematic_params_t::SOURCE_IDENTIFIED : stewart::kinematic_params_t::SOURCE_NOMINAL;
  p.platform = g.name;
  for (int i = 0; i < kLegs; ++i) {
    for (int k = 0; k < 3; ++k) {
      p.base_joints_mm[i][k] = g.B[static_cast<std::size_t>(i)](k);
      p.platform_joints_mm[i][k] = g.A[static_cast<std::size_t>(i)](k);
    }
    p.initial_offsets_mm[i] = g.S[static_cast<std::size_t>(i)];
  }
  p.r_a_mm = g.r_a();
  const Vec42 dz = g.parameters() - setup_.nominal.parameters();
  for (int k = 0; k < kParams; ++k) p.delta_zeta_mm[k] = dz[k];
  // k_i of the paper+scale model (leg length = S_i + q_i·(1 + k_i)); zero for the paper model.
  for (int i = 0; i < kLegs; ++i) p.actuator_scale[i] = g.k[static_cast<std::size_t>(i)];
  // Parameters loaded from a file (no result): the model their k_i need.
  p.model = !identified ? "" : r ? r->summary.model : (g.hasActuatorScale() ? "paper+scale" : "paper");
  if (r) {
    if (r->summary.has_std_dev) {
      for (int k = 0; k < kParams; ++k) p.std_dev_mm[k] = r->summary.std_dev[k];
      // Extension parameters follow the 42 in the model's order: the k_i for paper+scale.
      if (r->summary.model == "paper+scale" && r->summary.std_dev_params.size() == kParams + kLegs)
        for (int i = 0; i < kLegs; ++i) p.actuator_scale_std_dev[i] = r->summary.std_dev_params[kParams + i];
    }
    p.n_poses = r->n_calibration;
    p.n_validation = r->n_validation;
    p.iterations = r->summary.iterations;
    p.condition_number = r->summary.condition_number;
    p.before_mean_mm = r->validation.before.mean_mm;
    p.before_max_mm = r->validation.before.max_mm;
    p.after_mean_mm = r->validation.after.mean_mm;
    p.after_max_mm = r->validation.after.max_mm;
    p.before_mean_deg = r->validation.before.mean_deg;
    p.before_max_deg = r->validation.before.max_deg;
    p.after_mean_deg = r->validation.after.mean_deg;
    p.after_max_deg = r->validation.after.max_deg;
  }
}

void CalibrationLoop::publishParams() {
  params_.utime = messageUtime();
  out_.send(setup_.channels.params, params_, params_.utime);
}

}  // namespace stewart::daemon
