#include "daemon/replay.hpp"

#include "daemon/daemon.hpp"
#include "daemon/frame_assembler.hpp"
#include "daemon/image_decode.hpp"
#include "daemon/image_view.hpp"
#include "daemon/leg_buffer.hpp"
#include "daemon/log_reader.hpp"
#include "daemon/message_out.hpp"
#include "daemon/message_decode.hpp"

#include <bot_core/images_t.hpp>
#include <lcm/lcm-cpp.hpp>
#include <spdlog/spdlog.h>
#include <stewart/command_t.hpp>
#include <stewart/leg_readings_t.hpp>
#include <stewart/measured_pose_t.hpp>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <deque>
#include <filesystem>
#include <sys/stat.h>
#include <unistd.h>

namespace stewart::daemon {

namespace fs = std::filesystem;

namespace {

double wallSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string stem(const std::string& path) {
  std::string s = fs::path(path).filename().string();
  for (const char* ext : {".lcm", ".log"})
    if (s.size() > std::strlen(ext) && s.compare(s.size() - std::strlen(ext), std::strlen(ext), ext) == 0)
      s.resize(s.size() - std::strlen(ext));
  return s;
}

struct PendingPair {
  std::int64_t utime = 0, seq = 0;
  cv::Mat left, right;          ///< the pair's own buffers, or headers into `message`
  cv::Mat own_left, own_right;  ///< the own buffers while left/right point into `message`
  std::shared_ptr<const void> message;  ///< the log event whose GRAY pixels left/right point into
  std::array<vision::Detections, 2> detections;  ///< input.mode detections
  std::array<DetectionCounts, 2> counts;
};

/// One log through the pipeline.
class LogReplay {
 public:
  LogReplay(const DaemonConfig& cfg, const CalibrationSetup& setup, const StageFactory& factory,
            const ReplayOptions& opt, const std::string& log, const std::string& session_dir,
            const std::optional<std::string>& out_log)
      : cfg_(cfg), opt_(opt), log_path_(log), legs_(cfg.leg_buffer_capacity), stage_(factory()), assembler_(cfg) {
    res_.log = log;
    res_.session_dir = session_dir;
    if (out_log) {
      out_file_ = std::make_unique<lcm::LogFile>(*out_log, "w");
      if (!out_file_->good()) {
        res_.message = "cannot write the output log " + *out_log;
        out_file_.reset();
        open_error_ = true;
      }
    }
    log_out_ = std::make_unique<LogOut>(out_file_.get());
    CalibrationSetup s = setup;
    s.session_dir = session_dir;
    s.resume = opt.resume;
    s.synchronous_identification = true;
    loop_ = std::make_unique<CalibrationLoop>(s, out_file_ ? static_cast<MessageOut&>(*log_out_) : null_out_);
    const bool images = cfg.input_mode != InputMode::Detections;
    for (int i = 0; i < 4; ++i) {
      PendingPair p;
      if (images) {
        p.left.create(cfg.height, cfg.width, CV_8UC1);
        p.right.create(cfg.height, cfg.width, CV_8UC1);
      }
      for (auto& d : p.detections) d.reserve(kMaxTargets);
      free_.push_back(std::move(p));
    }
    m_.reason.reserve(256);
    rec_.reason.reserve(256);
  }

  ReplayLogResult run() {
    if (open_error_) return res_;
    const std::string err = loop_->open();
    if (!err.empty()) {
      res_.message = err;
      return res_;
    }
    LogReader in(log_path_);
    reader_ = &in;
    if (!in.good()) {
      res_.message = "cannot open " + log_path_ + " as an LCM log (missing or unreadable)";
      return res_;
    }
    struct stat st {};
    const double size = ::stat(log_path_.c_str(), &st) == 0 ? static_cast<double>(st.st_size) : 0.0;
    const double t0 = wallSeconds();
    Progress progress{*this, opt_.progress && ::isatty(STDERR_FILENO), t0};
    std::int64_t first_utime = -1, last_utime = -1;
    while (const lcm::LogEvent* ev = in.next()) {
      ++res_.events;
      if (first_utime < 0) first_utime = ev->timestamp;
      last_utime = std::max(last_utime, ev->timestamp);
      handle(*ev);
      if (opt_.progress) progress.show(size > 0 ? static_cast<double>(in.position()) / size : 0.0);
    }
    if (progress.tty) std::fprintf(stderr, "\n");
    const LogDamage dmg = in.damage();
    reportDamage(dmg, size);
    while (!pending_.empty()) emitOldest();
    loop_->finishIdentification();
    if (last_utime >= 0) loop_->tick(last_utime);
    res_.wall_s = wallSeconds() - t0;
    res_.log_s = first_utime >= 0 ? (last_utime - first_utime) * 1e-6 : 0.0;
    res_.result = loop_->result();
    res_.final_state = toString(loop_->state());
    const bool done = loop_->state() == ScheduleState::Done;
    // Damage inside the log (skipped bytes, lost events, a file shrinking under the replay) fails it; a
    // torn last event alone does not.
    res_.ok = done && dmg.resyncs == 0 && dmg.lost_events == 0 && dmg.shrank_to < 0;
    if (res_.events == 0) {
      // Nothing to replay: say what the file is instead of a damage report or an empty reason.
      res_.message = size <= 0 ? "the file is empty: no LCM event to replay"
                               : "not an LCM log: no event found in " + std::to_string(static_cast<long long>(size)) +
                                     " bytes (an LCM log starts with the event sync word 0xEDA1DA01)";
      if (out_file_) out_file_.reset();
      return res_;
    }
    std::string why = loop_->lastMessage();
    if (why.empty() && loop_->state() == ScheduleState::Idle)
      why = res_.pairs == 0 ? "no stereo pair in the log on " + inputChannels() + " (input.mode " + inputModeName() + ")" +
                                  detectionsHint()
                            : "the schedule was never started: give --start (as the live run had it) or log a START "
                              "command on " + cfg_.channels.command;
    if (why.empty() && !done)  // every FAILED line names its reason
      why = "the log ends before the schedule completed (" + std::to_string(res_.pairs) + " pairs on " + inputChannels() +
            ", input.mode " + inputModeName() + ")";
    const std::string outcome = done ? why : "schedule ended in " + res_.final_state + ": " + why;
    res_.message = res_.message.empty() ? outcome : outcome + "; " + res_.message;
    if (res_.bad_messages > 0) res_.message += "; " + refusedSummary();
    if (out_file_) out_file_.reset();  // flush and close
    return res_;
  }

  /// Progress on stderr: a line rewritten twice a second on a terminal, else one line per tenth of the log.
  struct Progress {
    const LogReplay& replay;
    bool tty;
    double t0, next = t0 + 0.5;
    int next_decile = 1;
    void show(double done) {
      const double now = wallSeconds();
      const char* state = toString(replay.loop_->state());
      if (tty && now >= next) {
        next = now + 0.5;
        const double rate = static_cast<double>(replay.res_.events) / std::max(now - t0, 1e-6);
        const double eta = done > 0 ? (now - t0) * (1 - done) / done : 0.0;
        std::fprintf(stderr, "\r%s: %5.1f%%  %8.0f events/s  ETA %5.0f s  %-12s", replay.log_path_.c_str(), 100 * done,
                     rate, eta, state);
      } else if (!tty && done * 10 >= next_decile) {
        std::fprintf(stderr, "%s: %d%% (%s)\n", replay.log_path_.c_str(), next_decile * 10, state);
        ++next_decile;
      }
    }
  };

  /// What the reader skipped or lost, and a torn last event, into the result's message.
  void reportDamage(const LogDamage& dmg, double size) {
    if (dmg.resyncs > 0) {
      res_.damaged = true;
      res_.message = "damaged: " + std::to_string(dmg.skipped_bytes) + " bytes skipped in " + std::to_string(dmg.resyncs) +
                     " place(s) from byte " + std::to_string(dmg.first_gap_at) + " on; the events after were processed";
    }
    if (size > 0 && static_cast<double>(dmg.good_end) < size) {
      // No further event after good_end: the log ends mid-event (truncated, or its writer was
      // stopped mid-write). Reported; not a failure by itself.
      res_.damaged = true;
      res_.message += std::string(res_.message.empty() ? "" : "; ") + "truncated or damaged at byte " +
                      std::to_string(dmg.good_end) + " of " + std::to_string(static_cast<long long>(size)) +
                      ": processed up to there (" + std::to_string(static_cast<long long>(size) - dmg.good_end) +
                      " bytes of a torn last event ignored)";
    }
    if (dmg.shrank_to >= 0) {
      res_.damaged = true;
      res_.message += std::string(res_.message.empty() ? "" : "; ") + "the file shrank to " +
                      std::to_string(dmg.shrank_to) + " bytes while it was read: what it held beyond was read as zeros";
    }
    if (dmg.lost_events > 0) {
      res_.damaged = true;
      res_.message += std::string(res_.message.empty() ? "" : "; ") + std::to_string(dmg.lost_events) + " events lost";
    }
  }

 private:
  void handle(const lcm::LogEvent& ev) {
    const Channels& ch = cfg_.channels;
    const auto size = static_cast<std::size_t>(std::max(ev.datalen, 0));
    if (ev.channel == ch.legs) {
      LegSample s;
      if (refuse(assembler_.legs(ev.data, size, s))) return;
      ++res_.legs;
      legs_.push(s);
      // Pairs whose utime this reading passed now interpolate as they did live.
      while (!pending_.empty() && pending_.front().utime < s.utime) emitOldest();
      // No pair for a second: the timeouts still run (as the live calibration thread does).
      if (last_pair_utime_ >= 0 && s.utime - last_pair_utime_ > 1'000'000) loop_->tick(s.utime - 1'000'000);
    } else if (cfg_.input_mode == InputMode::ImagesT && ev.channel == ch.stereo) {
      PendingPair& p = claimPair();
      // GRAY pixels are not copied: the pair keeps the log event they are in.
      p.own_left = p.left;
      p.own_right = p.right;
      const Reason r = assembler_.images(ev.data, size, p.left, p.right, p.utime, true);
      if (p.left.data != p.own_left.data || p.right.data != p.own_right.data) {
        if (r == Reason::None) {
          p.message = reader_->take();
        } else {  // refused after one image was borrowed: back to the own buffers
          p.left = p.own_left;
          p.right = p.own_right;
        }
      }
      if (refuse(r)) return;
      queuePair();
    } else if (cfg_.input_mode == InputMode::ImagePair && (ev.channel == ch.left || ev.channel == ch.right)) {
      // The same halves, paired by the same rule as live (the log's order is the arrival order).
      const HalfResult h = assembler_.half(ev.channel == ch.left ? 0 : 1, ev.data, size, 0);
      for (int i = 0; i < h.unpaired; ++i) refuse(Reason::ImageUnpaired);
      if (refuse(h.refused) || !h.complete) return;
      PendingPair& p = claimPair();
      std::int64_t received = 0;
      assembler_.takePair(p.left, p.right, p.utime, received);
      queuePair();
    } else if (cfg_.input_mode == InputMode::Detections && ev.channel == ch.detections) {
      PendingPair& p = claimPair();
      if (refuse(assembler_.detections(ev.data, size, p.detections, p.counts, p.utime))) return;
      queuePair();
    } else if (ev.channel == ch.detections) {
      ++detections_seen_;  // not our input (input.mode names images): only for the hint when no pair was found
    } else if (ev.channel == ch.command) {
      stewart::command_t c;
      if (refuse(decodeInto(c, ev.data, size, Reason::CommandInvalid, Reason::CommandInvalid))) return;
      if (c.command < 0) {  // internal event codes are not commands (as live)
        refuse(Reason::CommandInvalid);
        return;
      }
      loop_->onCommand(c.command, c.argument, c.sender, last_pair_utime_ >= 0 ? last_pair_utime_ : ev.timestamp);
    }
  }

  /// A log without images but with detections, replayed with an image input.mode: what to set.
  std::string detectionsHint() const {
    if (detections_seen_ == 0) return "";
    return "; the log holds " + std::to_string(detections_seen_) + " stewart.stereo_detections_t on " +
           cfg_.channels.detections + ": replay it with input.mode: detections (as scripts/demo's RUN/rig.yaml)";
  }

  std::string inputChannels() const {
    switch (cfg_.input_mode) {
      case InputMode::ImagesT: return cfg_.channels.stereo;
      case InputMode::ImagePair: return cfg_.channels.left + "/" + cfg_.channels.right;
      case InputMode::Detections: return cfg_.channels.detections;
    }
    return "?";
  }
  const char* inputModeName() const {
    switch (cfg_.input_mode) {
      case InputMode::ImagesT: return "images_t";
      case InputMode::ImagePair: return "image_pair";
      case InputMode::Detections: return "detections";
    }
    return "?";
  }

  /// The free pair the next images go into (the oldest pending one is given what there is
  /// when none is free: the legs stopped).
  PendingPair& claimPair() {
    if (free_.empty()) emitOldest();
    PendingPair& p = free_.back();
    if (p.message) {  // its pixels were the log event's: back to its own buffers
      p.message.reset();
      p.left = p.own_left;
      p.right = p.own_right;
    }
    return p;
  }
  /// The claimed pair is complete: on to the pending pairs, which wait for the legs past their utime.
  void queuePair() {
    PendingPair p = std::move(free_.back());
    free_.pop_back();
    p.seq = ++res_.pairs;
    pending_.push_back(std::move(p));
  }

  /// Counts a refused message by its reason; true when there was one.
  bool refuse(Reason r) {
    if (r == Reason::None) return false;
    ++res_.bad_messages;
    refused_.add(r);
    return true;
  }

  /// "2 messages refused (leg.truncated 1, command.invalid 1)", or "" when none was.
  std::string refusedSummary() const {
    if (res_.bad_messages == 0) return "";
    std::string s = std::to_string(res_.bad_messages) + " message(s) refused (";
    const char* sep = "";
    for (std::size_t i = 1; i < kReasonCount; ++i) {
      const std::int64_t n = refused_.get(static_cast<Reason>(i));
      if (n == 0) continue;
      s += sep + std::string(reasonName(static_cast<Reason>(i))) + " " + std::to_string(n);
      sep = ", ";
    }
    return s + ")";
  }

  /// The oldest pending pair through legs → (measurement) → calibration loop.
  void emitOldest() {
    PendingPair p = std::move(pending_.front());
    pending_.pop_front();
    const LegLookup legs = legs_.at(p.utime, cfg_.leg_hold_us);
    rec_.utime = p.utime;
    rec_.seq = p.seq;
    rec_.dropped = false;
    rec_.legs_status = legs.status;
    rec_.q = legs.q;
    rec_.valid = false;
    rec_.reason.clear();
    const bool stateful = stage_->stateful();
    const bool wanted = loop_->onFrameLegs(rec_);
    if (wanted || stateful || out_file_ || opt_.measure_all) {
      if (cfg_.input_mode == InputMode::Detections)
        stage_->measure(StereoInput{nullptr, nullptr, p.utime, &p.detections, &p.counts}, m_);
      else
        stage_->measure(StereoInput{&p.left, &p.right, p.utime}, m_);
      ++res_.measured;
      fillFrameRecord(m_, legs, p.utime, p.seq, rec_);
      if (out_file_) {
        fillMeasuredPose(m_, legs, p.utime, p.seq, pose_msg_);
        pose_msg_.stage = stage_->name();
        log_out_->send(cfg_.channels.pose, pose_msg_, p.utime);
      }
    }
    if (wanted) loop_->onFramePose(rec_);
    loop_->tick(p.utime);
    last_pair_utime_ = p.utime;
    free_.push_back(std::move(p));
  }

  const DaemonConfig& cfg_;
  const ReplayOptions& opt_;
  std::string log_path_;
  ReplayLogResult res_;
  ReasonCounters refused_;
  bool open_error_ = false;
  LegBuffer legs_;
  std::unique_ptr<MeasurementStage> stage_;
  std::unique_ptr<lcm::LogFile> out_file_;
  std::unique_ptr<LogOut> log_out_;
  NullOut null_out_;
  std::unique_ptr<CalibrationLoop> loop_;
  std::deque<PendingPair> pending_;
  std::vector<PendingPair> free_;
  FrameAssembler assembler_;
  stewart::measured_pose_t pose_msg_;
  Measurement m_;
  FrameRecord rec_;
  std::int64_t last_pair_utime_ = -1;
  std::int64_t detections_seen_ = 0;
  LogReader* reader_ = nullptr;  ///< the log being read (run())
};

}  // namespace

std::vector<ReplayLogResult> runReplay(const DaemonConfig& cfg, const CalibrationSetup& setup,
                                       const StageFactory& factory, const ReplayOptions& opt) {
  std::vector<ReplayLogResult> results;
  const bool several = opt.logs.size() > 1;
  for (const std::string& log : opt.logs) {
    const std::string dir = several ? opt.out_dir + "/" + stem(log) : opt.out_dir;
    std::optional<std::string> out_log = opt.out_log;
    if (out_log && several) out_log = fs::path(*out_log).replace_extension().string() + "-" + stem(log) + ".lcm";
    ReplayLogResult r;
    try {
      LogReplay replay(cfg, setup, factory, opt, log, dir, out_log);
      r = replay.run();
    } catch (const std::exception& e) {
      r.log = log;
      r.session_dir = dir;
      r.ok = false;
      r.message = std::string("internal error: ") + e.what();
    }
    std::string after;
    if (r.result) {
      char buf[200];
      std::snprintf(buf, sizeof buf, "; held-out error %.4f -> %.4f mm, %.4f -> %.4f deg (%s)",
                    r.result->validation.before.mean_mm, r.result->validation.after.mean_mm,
                    r.result->validation.before.mean_deg, r.result->validation.after.mean_deg,
                    r.result->accepted ? "accepted" : "not accepted");
      after = buf;
    }
    std::fprintf(stdout, "%s: %s — %lld events, %lld pairs (%lld measured), %.1f s of log in %.1f s (%.1fx real time), "
                         "state %s%s; %s\n",
                 log.c_str(), r.ok ? "OK" : "FAILED", static_cast<long long>(r.events), static_cast<long long>(r.pairs),
                 static_cast<long long>(r.measured), r.log_s, r.wall_s, r.wall_s > 0 ? r.log_s / r.wall_s : 0.0,
                 r.final_state.empty() ? "-" : r.final_state.c_str(), after.c_str(), r.message.c_str());
    std::fflush(stdout);
    results.push_back(std::move(r));
  }
  return results;
}

}  // namespace stewart::daemon
