#include "daemon/calibd.hpp"

#include "daemon/calibration_loop.hpp"
#include "daemon/config.hpp"
#include "daemon/daemon.hpp"
#include "daemon/message_out.hpp"
#include "daemon/replay.hpp"
#include "daemon/schedule/dry_run.hpp"
#include "daemon/stage_factory.hpp"
#include "common/config_error.hpp"
#include "common/exit_codes.hpp"
#include "kinematics/geometry_yaml.hpp"
#include "kinematics/schedule_io.hpp"
#include "common/yaml_util.hpp"

#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <malloc.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <memory>
#include <optional>

namespace stewart::daemon {

namespace {

std::atomic<bool> g_stop{false};
std::atomic<int> g_signal{0};
static_assert(std::atomic<bool>::is_always_lock_free, "signal handler needs a lock-free flag");

// A C-linkage name is global even inside an anonymous namespace: it must not clash with a test rig's main.
extern "C" void calibdOnSignal(int sig) {
  g_signal.store(sig);
  g_stop.store(true);
}

// The project's exit-code table (common/exit_codes.hpp, README "Exit codes"), in the daemon's words.
constexpr int kStopped = exit_code::kOk, kLcmFailed = exit_code::kFailed, kConfig = exit_code::kBadInput,
              kLcmOpen = exit_code::kLcmUnavailable, kInternal = exit_code::kInternal,
              kReplayFailed = exit_code::kReplayFailed;

/// The command line.
struct Options {
  std::string config_path, lcm_url, legs_url, out_url, log_level = "info", role = "calibrate";
  int rt_priority = -1;
  bool start = false, no_progress = false, measure_all = false, confirm_each = false, dry_run = false;
  std::string session_dir, resume_dir, params_path, schedule_path, out_dir, out_log;
  std::vector<std::string> replay_logs;
  bool replay_resume = false;  ///< --replay --resume DIR: continue the journal(s) in DIR
  bool replay() const { return !replay_logs.empty(); }
  bool detect() const { return role == "detect"; }
};

/// Fills `o`; returns the exit code when the program ends here (--help, a bad command line).
std::optional<int> parseCommandLine(int argc, char** argv, Options& o) {
  CLI::App app{"stewart-calibd: real-time stereo measurement of a Stewart platform (stewart-calib).\n"
               "Exit codes: 0 stopped by SIGINT/SIGTERM, 1 LCM failed while running, 2 bad command line or\n"
               "configuration, 3 LCM could not be opened, 4 internal error, 5 a replayed log failed (--replay)."};
  app.add_option("--config", o.config_path, "configuration YAML (e.g. config/rig.yaml)")->required();
  app.add_option("--role", o.role, "calibrate (default): images or detections (input.mode) in, poses, schedule and "
                                   "parameters out; detect: the camera host's detection role, images in, "
                                   "stewart.stereo_detections_t out (channels.detections)")
      ->check(CLI::IsMember({"calibrate", "detect"}));
  app.add_option("--lcm-url", o.lcm_url, "LCM URL; overrides lcm_url of the config "
                                         "(default udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304)");
  app.add_option("--out-lcm-url", o.out_url, "--role detect: publish the detections and the detect status on this "
                                              "LCM URL (e.g. ttl=1 towards the calibration host) while the images "
                                              "come on --lcm-url (ttl=0: they stay on the camera host)");
  app.add_option("--lcm-url-legs", o.legs_url, "separate LCM URL (another port) for the leg readings; overrides "
                                               "lcm_url_legs of the config");
  app.add_option("--realtime-priority", o.rt_priority,
                 "SCHED_FIFO priority of the receive thread and the workers (0 = normal); overrides realtime.* of the config")
      ->check(CLI::Range(0, 99));
  app.add_flag("--start", o.start, "start the schedule at once (else on a START command; calibration.start in the config)");
  app.add_flag("--confirm-each", o.confirm_each, "wait for a CONTINUE command (stewart-command continue) before every "
                                                "move; safety.confirm_each in the config (docs/bringup.md)");
  app.add_flag("--dry-run", o.dry_run, "check every pose of the schedule against the workspace and the safety envelope "
                                      "(order, steps, move times), print the table and exit: 0 all accepted, 1 some refused");
  app.add_option("--schedule", o.schedule_path, "schedule file (stewart schedule generate); overrides calibration.schedule");
  app.add_option("--session", o.session_dir, "session directory for the journal and results "
                                             "(default: calibration.session_root/cal-<UTC time>)");
  app.add_option("--resume", o.resume_dir, "continue the session in this directory (its journal) where it stopped; "
                                           "with --replay: continue the replay's journal(s) in DIR");
  app.add_option("--params", o.params_path, "start with these (previously identified) parameters: a geometry YAML");
  app.add_option("--replay", o.replay_logs, "reprocess these LCM logs (no network) instead of running live");
  app.add_option("--out", o.out_dir, "replay: output directory (one log: the session; several: one folder per log)");
  app.add_option("--out-log", o.out_log, "replay: also write the outputs (poses, schedule, parameters) into this LCM log");
  app.add_flag("--no-progress", o.no_progress, "replay: no progress lines on stderr");
  app.add_flag("--measure-all", o.measure_all, "replay: measure every pair (not only the ones the schedule needs)");
  app.add_option("--log-level", o.log_level, "trace, debug, info, warn, error")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? kStopped : kConfig;
  }
  if (o.replay() && !o.resume_dir.empty()) {
    if (o.out_dir.empty()) o.out_dir = o.resume_dir;
    o.replay_resume = true;
  }
  return std::nullopt;
}

/// Heap policy and logging, before anything else runs.
void setUpProcess(const std::string& log_level) {
  // Memory stays flat (DESIGN.md, real-time path): LCM reassembles every large message in a
  // fresh malloc() buffer. Keeping such buffers on the heap (mmap threshold above the largest
  // message, no trimming) lets every message reuse the same resident pages: RSS flat to 0.00 MiB
  // over 60 s at 20 Hz and no page faults per message (p50 6.5 ms instead of 10.4 ms); mmapped
  // buffers (a 512 KiB threshold) make RSS jump by the message in flight (5.6 MiB).
  // Replay keeps the same policy for its log events.
  mallopt(M_MMAP_THRESHOLD, 256 * 1024 * 1024);
  mallopt(M_TRIM_THRESHOLD, 512 * 1024 * 1024);
  mallopt(M_ARENA_MAX, 2);
  // Logs on stderr; stdout carries only results (the replay's summary lines).
  spdlog::set_default_logger(spdlog::stderr_color_mt("stewart-calibd"));
  spdlog::set_level(spdlog::level::from_str(log_level));
  spdlog::set_pattern("%Y-%m-%dT%H:%M:%S.%e %^%l%$ stewart-calibd: %v");
  // Unknown / duplicate keys of the other YAML files (platform, schedule, layout, stereo rig, bb_T_ee) in the
  // daemon's log, like rig.yaml's start-up remarks.
  yaml::setWarningSink([](const std::string& m) { spdlog::warn("{}", m); });
}

/// The configuration file with the command line's overrides.
DaemonConfig loadConfig(const Options& o, const StageRegistry& stages) {
  DaemonConfig cfg = loadDaemonConfig(o.config_path, stages);
  if (!o.lcm_url.empty()) cfg.lcm_url = o.lcm_url;
  if (!o.legs_url.empty()) cfg.legs_lcm_url = o.legs_url;
  if (o.rt_priority >= 0) cfg.receive_priority = cfg.worker_priority = o.rt_priority;
  if (!o.schedule_path.empty()) cfg.calibration.schedule_path = o.schedule_path;
  if (o.start) cfg.calibration.autostart = true;
  if (o.confirm_each) cfg.calibration.schedule.confirm_each = true;
  return cfg;
}

/// False (with the reason logged) when the options ask for what the configuration cannot do.
bool modesPossible(const Options& o, const DaemonConfig& cfg) {
  if (o.detect() && (o.replay() || o.start || !o.resume_dir.empty() || !o.session_dir.empty())) {
    spdlog::error("--role detect only detects live images: --replay, --start, --session and --resume are the "
                  "calibration daemon's");
    return false;
  }
  if (!o.out_url.empty() && !o.detect()) {
    spdlog::error("--out-lcm-url is the detect role's (--role detect): the calibration daemon publishes on --lcm-url");
    return false;
  }
  if (o.replay() && o.out_dir.empty()) {
    spdlog::error("--replay needs --out DIR (where the session files go)");
    return false;
  }
  if (!cfg.calibration.schedule_path && (o.start || o.replay() || !o.resume_dir.empty())) {
    spdlog::error("{}: calibration.schedule: not set — name a schedule file (stewart schedule generate) in the config "
                  "or with --schedule",
                  cfg.source);
    return false;
  }
  return true;
}

/// The calibration loop's setup ([D2]) when a schedule is configured.
std::optional<CalibrationSetup> calibrationSetup(const DaemonConfig& cfg, const Options& o) {
  if (!cfg.calibration.schedule_path || o.detect()) return std::nullopt;
  CalibrationSetup s;
  s.channels = cfg.channels;
  s.nominal = cfg.platform;
  s.current = o.params_path.empty() ? cfg.platform : loadGeometry(o.params_path);
  s.params_source = o.params_path.empty() ? cfg.platform_path : o.params_path;
  s.params_identified = !o.params_path.empty();
  s.schedule_path = *cfg.calibration.schedule_path;
  s.schedule = loadSchedule(s.schedule_path);
  s.config = cfg.calibration;
  s.status_period_us = cfg.status_period_us;
  if (o.replay()) {
    s.session_dir = o.out_dir;  // per log: runReplay
  } else if (!o.resume_dir.empty()) {
    s.session_dir = o.resume_dir;
    s.resume = true;
    s.config.autostart = true;
  } else {
    s.session_dir = !o.session_dir.empty() ? o.session_dir
                                           : cfg.calibration.session_root + "/" + calibrationIdFor(wallMicros());
  }
  spdlog::info("schedule {}: {} calibration + {} validation poses; session {}; parameters from {}", s.schedule_path,
               s.schedule.calibration.size(), s.schedule.validation.size(), s.session_dir, s.params_source);
  return s;
}

/// What a stage learns once (bb_T_ee) is kept in the session and read back on --resume. Replay of
/// several logs: one session per log, nothing kept across them.
StageSession stageSession(const std::optional<CalibrationSetup>& setup, const Options& o) {
  if (!setup || (o.replay() && o.replay_logs.size() != 1)) return {};
  return {setup->session_dir, o.replay() ? o.replay_resume : setup->resume};
}

int replayLogs(const DaemonConfig& cfg, const CalibrationSetup& setup, const StageFactory& factory, const Options& o) {
  ReplayOptions ro;
  ro.logs = o.replay_logs;
  ro.out_dir = o.out_dir;
  if (!o.out_log.empty()) ro.out_log = o.out_log;
  ro.progress = !o.no_progress;
  ro.resume = o.replay_resume;
  ro.measure_all = o.measure_all;
  const auto results = runReplay(cfg, setup, factory, ro);
  int failed = 0;
  for (const auto& r : results) failed += r.ok ? 0 : 1;
  if (failed) spdlog::error("{} of {} logs failed (reasons above)", failed, results.size());
  return failed ? kReplayFailed : kStopped;
}

/// Opens the LCM of `url`; null (with the reason logged) when it cannot.
std::unique_ptr<lcm::LCM> openLcm(const std::string& url, const char* what) {
  auto lcm = std::make_unique<lcm::LCM>(url);
  if (lcm->good()) return lcm;
  spdlog::error("cannot open LCM with {} '{}': check the URL; for udpm the multicast route "
                "(ip route add 224.0.0.0/4 dev IFACE) — or run inside scripts/netns-run",
                what, url);
  return nullptr;
}

/// The live daemon until SIGINT/SIGTERM or a fault.
int runLive(const DaemonConfig& cfg, const std::optional<CalibrationSetup>& setup, const StageFactory& factory,
            Role role, const std::string& out_url) {
  struct sigaction sa {};
  sa.sa_handler = calibdOnSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  const std::unique_ptr<lcm::LCM> lcm = openLcm(cfg.lcm_url, "URL");
  if (!lcm) return kLcmOpen;
  std::unique_ptr<lcm::LCM> legs_lcm;
  if (cfg.legs_lcm_url && !(legs_lcm = openLcm(*cfg.legs_lcm_url, "the legs URL")))
    return kLcmOpen;
  spdlog::info("config {}; platform {}; LCM {}", cfg.source, cfg.platform_path, cfg.lcm_url);
  std::unique_ptr<LcmOut> out;
  std::unique_ptr<CalibrationLoop> loop;
  if (setup) {
    out = std::make_unique<LcmOut>(*lcm);
    loop = std::make_unique<CalibrationLoop>(*setup, *out);
    const std::string err = loop->open();
    if (!err.empty()) {
      spdlog::error("session: {}", err);
      return kConfig;
    }
  }
  std::unique_ptr<lcm::LCM> out_lcm;
  if (!out_url.empty()) {
    if (!(out_lcm = openLcm(out_url, "the output URL"))) return kLcmOpen;
    spdlog::info("detections and status out on {}", out_url);
  }
  Daemon daemon(cfg, *lcm, factory, role == Role::Detect ? nullptr : legs_lcm.get(), loop.get(), role);
  daemon.setOutput(out_lcm.get());
  daemon.start();
  const bool ok = daemon.receiveLoop(g_stop);
  daemon.shutdown();
  if (!daemon.fault().empty()) {
    spdlog::error("stopped: {}", daemon.fault());
    return kInternal;
  }
  if (!ok) return kLcmFailed;
  spdlog::info("stopped by {}", g_signal.load() == SIGTERM ? "SIGTERM" : "SIGINT");
  return kStopped;
}

/// --dry-run: the schedule against the workspace and the envelope, nothing sent.
int dryRunSchedule(const DaemonConfig& cfg, const Options& o) {
  if (!cfg.calibration.schedule_path) {
    spdlog::error("{}: calibration.schedule: not set — --dry-run checks a schedule (or give --schedule)", cfg.source);
    return kConfig;
  }
  const Geometry current = o.params_path.empty() ? cfg.platform : loadGeometry(o.params_path);
  const Schedule schedule = loadSchedule(*cfg.calibration.schedule_path);
  const ScheduleOptions& so = cfg.calibration.schedule;
  const DryRunReport r = dryRun(current, schedule, so);
  std::printf("dry run of %s with %s (%s)\n%s", cfg.calibration.schedule_path->c_str(),
              o.params_path.empty() ? cfg.platform_path.c_str() : o.params_path.c_str(),
              so.confirm_each ? "confirm each move" : "no operator gate", formatDryRun(r, so.envelope).c_str());
  if (!so.envelope.limited()) std::printf("note: no safety envelope configured (safety: in %s)\n", cfg.source.c_str());
  return r.refused ? exit_code::kFailed : kStopped;
}

int run(const Options& o, const StageRegistry& stages) {
  const DaemonConfig cfg = loadConfig(o, stages);
  if (o.dry_run) return dryRunSchedule(cfg, o);
  if (!modesPossible(o, cfg)) return kConfig;
  const std::optional<CalibrationSetup> setup = calibrationSetup(cfg, o);
  const StageFactory factory = makeStageFactory(cfg, stageSession(setup, o));
  return o.replay() ? replayLogs(cfg, *setup, factory, o)
                    : runLive(cfg, setup, factory, o.detect() ? Role::Detect : Role::Calibrate, o.out_url);
}

}  // namespace

int runCalibd(int argc, char** argv, const StageRegistry& stages) {
  Options o;
  if (const std::optional<int> rc = parseCommandLine(argc, argv, o)) return *rc;
  setUpProcess(o.log_level);
  try {
    return run(o, stages);
  } catch (const ConfigError& e) {
    spdlog::error("configuration: {}", e.what());
    return kConfig;
  } catch (const std::exception& e) {
    spdlog::error("internal error: {}", e.what());
    return kInternal;
  }
}

}  // namespace stewart::daemon
