#include "daemon/calibration_loop.hpp"

#include "common/fnv1a.hpp"
#include "daemon/calibration/session_files.hpp"
#include "daemon/schedule/passive_capture.hpp"
#include "daemon/schedule/schedule_runner.hpp"
#include "kinematics/schedule_io.hpp"

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include <cstdio>
#include <ctime>
#include <filesystem>

namespace stewart::daemon {

namespace {

/// The schedule's fingerprint in the journal header. Its basis is not FNV-1a's own (a digit short): journals
/// carry fingerprints made with this one, and --resume compares them.
std::string fingerprint(const std::string& text) { return fnv1a64Hex(text, 1469598103934665603ull); }

}  // namespace

std::string calibrationIdFor(std::int64_t utime) {
  const std::time_t t = static_cast<std::time_t>(utime / 1000000);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "cal-%Y%m%dT%H%M%SZ", &tm);
  return buf;
}

CalibrationLoop::CalibrationLoop(CalibrationSetup setup, CalibrationOutput& out)
    : CalibrationLoop(std::move(setup), &out, nullptr) {}

CalibrationLoop::CalibrationLoop(CalibrationSetup&& setup, CalibrationOutput* out,
                                 std::unique_ptr<CalibrationOutput> owned)
    : setup_(std::move(setup)), owned_out_(std::move(owned)), out_(out ? *out : *owned_out_),
      watchdog_(setup_.config.watchdog), job_(setup_.synchronous_identification, setup_.fault_injector) {
  calibration_id_ = std::filesystem::path(setup_.session_dir).filename().string();
  ScheduleSink& sink = *this;
  if (setup_.config.passive)
    mode_ = std::make_unique<PassiveCapture>(setup_.current, setup_.schedule, sink, setup_.config.passive_options);
  else
    mode_ = std::make_unique<ScheduleRunner>(setup_.current, setup_.schedule, sink, setup_.config.schedule);
  start_pending_ = setup_.config.autostart;
  setParams(setup_.current, setup_.params_identified, nullptr);
}

CalibrationLoop::~CalibrationLoop() {
  job_.join();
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

bool CalibrationLoop::finished() const {
  const ScheduleState s = state();
  return (s == ScheduleState::Done || s == ScheduleState::Fault || s == ScheduleState::Aborted) && !identifying_;
}

void CalibrationLoop::advanceClock(std::int64_t t) {
  if (!have_clock_ || t > now_) now_ = t;
  if (!have_clock_) next_status_ = now_;
  have_clock_ = true;
}

bool CalibrationLoop::startRefused() {
  if (!mode_->drivesPlatform() || foreign_seen_ < 0 || now_ - foreign_seen_ >= kForeignDriverHold_us) return false;
  publishStatus("start refused: another stewart-calibd (session " + foreign_driver_ + ") was driving the platform " +
                std::to_string((now_ - foreign_seen_) / 1000) + " ms ago — stop it, then START again");
  return true;
}

void CalibrationLoop::maybeStart() {
  if (!start_pending_) return;
  start_pending_ = false;
  if (startRefused()) return;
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
  if (last < 0) {
    schedule_start_ = now_;
    mode_->start(now_);
    return;
  }
  // Replay of the same input continues right after the journal's last entry:
  // resume at that time so that every later transition happens as it did.
  const std::int64_t at = now_ - last < 1'000'000 ? last : now_;
  std::vector<std::pair<int, std::string>> skips;
  for (const auto& k : loaded_skips_) skips.emplace_back(k.index, k.reason);
  schedule_start_ = at;
  mode_->resume(at, loaded_, skips);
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
  } else {
    watchdog_.legsSeen(r.utime);
    mode_->onLegs(r.utime, r.q);
  }
  afterRecord();
  return mode_->wantsPoses();
}

void CalibrationLoop::onFramePose(const FrameRecord& r) {
  if (!r.valid) ++counters_.frames_invalid;  // among the pairs the schedule needed (as in replay)
  mode_->onPose(r.utime, r.pose, r.covariance, r.valid, r.reason);
  afterRecord();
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
  const ScheduleState st = mode_->state();
  if (mode_->drivesPlatform() && st != ScheduleState::Idle && st != ScheduleState::Done &&
      st != ScheduleState::Fault && st != ScheduleState::Aborted)
    mode_->abort(now_, why + " (then --resume this session)");
  if (first) publishStatus(why);
}

void CalibrationLoop::onCommand(std::int8_t code, const std::string& argument, const std::string& sender,
                                std::int64_t now) {
  if (code == kForeignPoseRequestEvent) {
    onForeignPoseRequest(argument, now);
    return;
  }
  ++counters_.commands;
  const std::string who = sender.empty() ? "unknown sender" : sender;
  spdlog::info("command {} from {}{}", static_cast<int>(code), who, argument.empty() ? "" : " (" + argument + ")");
  if (now < 0 && !have_clock_) {
    // No stereo pair yet, so no clock: a START waits for the first pair; nothing else applies in IDLE.
    if (code == command::kStart) start_pending_ = true;
    publishStatus(code == command::kStart ? "start requested by " + who + ": waiting for the first stereo pair"
                                          : "command " + std::to_string(code) + " from " + who +
                                                " ignored: no stereo pair received yet");
    return;
  }
  advanceClock(now);
  switch (code) {
    case command::kStart:
      start_pending_ = true;
      maybeStart();
      break;
    case command::kAbort: mode_->abort(now_, argument.empty() ? "abort command from " + who : argument); break;
    case command::kReset:
      if (identifying_) publishStatus("reset refused: identification is running");
      else mode_->reset(now_);
      break;
    case command::kIdentifyNow:
      if (!identifying_) mode_->identifyNow(now_);
      break;
    case command::kSkipPose: mode_->skip(now_); break;
    case command::kContinue: mode_->confirm(now_); break;
    default: publishStatus("unknown command " + std::to_string(code) + " from " + who + " ignored");
  }
}

void CalibrationLoop::tick(std::int64_t now) {
  advanceClock(now);
  mode_->tick(now_);
  const std::string why = watchdog_.checkLegs(now_, mode_->drivesPlatform() && driving(mode_->state()));
  if (!why.empty()) watchdogAbort(why);
  if (now_ >= next_status_) {
    retryJournal();
    publishStatus(journal_.pending() ? "journal: " + journal_error_ : std::string());
    publishParams();
    while (next_status_ <= now_) next_status_ += setup_.status_period_us;
  }
}

void CalibrationLoop::camerasSilent(std::int64_t silent_us) {
  if (!have_clock_) return;
  const std::string why = watchdog_.checkCameras(silent_us, mode_->drivesPlatform() && driving(mode_->state()));
  if (!why.empty()) watchdogAbort(why);
}

void CalibrationLoop::watchdogAbort(const std::string& why) {
  // No further pose is requested: ABORTED is published (schedule status) with the reason.
  spdlog::error("{}", why);
  mode_->abort(now_, why);
}

void CalibrationLoop::heartbeat(std::int64_t wall_now) {
  if (have_clock_ || wall_now < next_heartbeat_) return;
  next_heartbeat_ = wall_now + setup_.status_period_us;
  heartbeat_utime_ = wall_now;
  publishStatus({});
  publishParams();
}

void CalibrationLoop::finishIdentification() {
  job_.join();
  deliverEvents();
}

void CalibrationLoop::afterRecord() {
  // Synchronous identification (replay) finished inside an input: applied with this record, or with the
  // next one when a command or a timeout completed the schedule — the same point of the input every time.
  if (setup_.synchronous_identification) deliverEvents();
}

void CalibrationLoop::deliverEvents() {
  std::optional<IdentificationOutcome> o;
  {
    std::lock_guard<std::mutex> lock(inbox_mutex_);
    o.swap(inbox_);
  }
  if (o) onIdentified(std::move(*o));
}

// --- ScheduleSink ------------------------------------------------------------

void CalibrationLoop::requestPose(const PoseTarget& t) {
  PoseRequest m;
  m.utime = now_;
  m.calibration_id = calibration_id_;
  m.target = t;
  m.leg_tolerance_mm = setup_.config.schedule.leg_tolerance_mm;
  out_.poseRequest(m);
}

void CalibrationLoop::stateChanged(ScheduleState s, const PoseTarget*, const std::string& message) {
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
  SkipRecord k;
  k.index = t.index;
  k.utime = now_;
  k.reason = reason;
  const std::string err = journal_.appendSkip(k);
  if (!err.empty()) journalFailed(err);
  spdlog::warn("pose {} skipped: {}", t.index + 1, reason);
}

void CalibrationLoop::startIdentification(const std::vector<CapturedSample>& samples) {
  if (identifying_) return;
  identifying_ = true;
  if (identification_start_ < 0) identification_start_ = now_;
  CalibrationOptions o = setup_.config.identification;
  o.expected_validation = static_cast<int>(setup_.schedule.validation.size());
  job_.start(setup_.current, samples, o, [this](IdentificationOutcome&& done) {
    {
      std::lock_guard<std::mutex> lock(inbox_mutex_);
      inbox_ = std::move(done);
    }
    if (wake_) wake_();
  });
}

void CalibrationLoop::onIdentified(IdentificationOutcome&& o) {
  identification_wall_s_ = o.wall_s;
  result_ = std::move(o.result);
  SessionFiles written;
  const std::string err = writeSessionFiles(setup_.session_dir, calibration_id_, setup_.current, *result_,
                                            o.samples, &written, reportExtra());
  std::string msg = (result_->accepted ? "parameters identified: " : "parameters NOT accepted: ") + result_->reason;
  if (!err.empty()) {
    msg += "; writing the session files failed: " + err;
    spdlog::error("{}", err);
  }
  if (result_->accepted) {
    setParams(result_->summary.identified, true, &*result_);
    spdlog::info("identified geometry written to {}", written.geometry);
  }
  identifying_ = false;
  mode_->identificationFinished(now_, result_->accepted, msg);
  if (result_->accepted) publishParams();
}

std::string CalibrationLoop::reportExtra() const {
  const double schedule_s =
      schedule_start_ >= 0 && identification_start_ >= 0 ? (identification_start_ - schedule_start_) * 1e-6 : 0.0;
  const nlohmann::json j{{"session_dir", setup_.session_dir},
                         {"schedule_file", setup_.schedule_path},
                         {"parameters_from", setup_.params_source},
                         {"mode", mode_->name()},
                         {"schedule_s", schedule_s},
                         {"identification_s", identification_wall_s_},
                         {"frames", counters_.frames},
                         {"frames_dropped", counters_.frames_dropped},
                         {"frames_invalid", counters_.frames_invalid},
                         {"frames_without_legs", counters_.frames_without_legs},
                         {"poses_skipped", static_cast<int>(mode_->skipped().size())},
                         {"skipped", mode_->skipped()}};
  return j.dump();
}

void CalibrationLoop::publishStatus(const std::string& message) {
  if (!message.empty()) last_message_ = message;
  ScheduleReport m;
  m.utime = messageUtime();
  m.calibration_id = calibration_id_;
  m.state = state();
  m.passive = !mode_->drivesPlatform();
  m.index = mode_->index();
  m.total = static_cast<int>(setup_.schedule.calibration.size() + setup_.schedule.validation.size());
  for (const auto& c : samples()) (c.validation ? m.captured_validation : m.captured_calibration)++;
  m.skipped = static_cast<int>(mode_->skipped().size());
  m.message = message.empty() ? last_message_ : message;
  out_.scheduleStatus(m);
}

void CalibrationLoop::setParams(const Geometry& g, bool identified, const CalibrationResult* r) {
  ParameterSet& p = params_;
  p = ParameterSet{};
  p.calibration_id = identified ? (r ? calibration_id_ : setup_.params_source) : "";
  p.identified = identified;
  p.geometry = g;
  p.delta_zeta = g.parameters() - setup_.nominal.parameters();
  // Parameters loaded from a file (no result): the model their k_i need.
  p.model = !identified ? "" : r ? r->summary.model : (g.hasActuatorScale() ? "paper+scale" : "paper");
  if (!r) return;
  p.has_figures = true;
  IdentificationFigures& f = p.figures;
  f.has_std_dev = r->summary.has_std_dev;
  if (f.has_std_dev) {
    f.std_dev = r->summary.std_dev;
    // Extension parameters follow the 42 in the model's order: the k_i for paper+scale.
    if (r->summary.model == "paper+scale" && r->summary.std_dev_params.size() == kParams + kLegs)
      f.actuator_scale_std_dev = r->summary.std_dev_params.tail<kLegs>();
  }
  f.n_poses = r->n_calibration;
  f.n_validation = r->n_validation;
  f.iterations = r->summary.iterations;
  f.condition_number = r->summary.condition_number;
  f.validation = r->validation;
}

void CalibrationLoop::publishParams() {
  params_.utime = messageUtime();
  out_.parameters(params_);
}

}  // namespace stewart::daemon
