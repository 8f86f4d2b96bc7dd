// stewart-calibd: the calibration daemon (daemon/README.md).
//   stewart-calibd --config FILE [--lcm-url URL] [--start] [--session DIR | --resume DIR] [--params FILE]
//   stewart-calibd --config FILE --replay LOG.lcm [LOG2.lcm …] --out DIR [--out-log OUT.lcm] [--resume]
// Exit codes: 0 stopped by SIGINT/SIGTERM (replay: every log OK), 1 LCM failed while running,
// 2 bad command line or configuration, 3 LCM could not be opened, 4 internal error, 5 a replayed log failed.
#include "daemon/calibration_loop.hpp"
#include "daemon/config.hpp"
#include "daemon/daemon.hpp"
#include "daemon/message_out.hpp"
#include "daemon/replay.hpp"
#include "kinematics/geometry_yaml.hpp"
#include "kinematics/schedule_io.hpp"
#include "common/yaml_util.hpp"
#include "daemon/stage_factory.hpp"
#include "common/config_error.hpp"

#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <malloc.h>

#include <atomic>
#include <csignal>
#include <iostream>
#include <memory>

namespace {

std::atomic<bool> g_stop{false};
std::atomic<int> g_signal{0};
static_assert(std::atomic<bool>::is_always_lock_free, "signal handler needs a lock-free flag");

extern "C" void onSignal(int sig) {
  g_signal.store(sig);
  g_stop.store(true);
}

enum Exit : int { kStopped = 0, kLcmFailed = 1, kConfig = 2, kLcmOpen = 3, kInternal = 4, kReplayFailed = 5 };

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"stewart-calibd: real-time stereo measurement of a Stewart platform (stewart-calib).\n"
               "Exit codes: 0 stopped by SIGINT/SIGTERM, 1 LCM failed while running, 2 bad command line or\n"
               "configuration, 3 LCM could not be opened, 4 internal error, 5 a replayed log failed (--replay)."};
  std::string config_path, lcm_url, log_level = "info";
  int rt_priority = -1;
  std::string legs_url;
  app.add_option("--config", config_path, "configuration YAML (e.g. config/rig.yaml)")->required();
  app.add_option("--lcm-url", lcm_url, "LCM URL; overrides lcm_url of the config "
                                       "(default udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304)");
  app.add_option("--lcm-url-legs", legs_url, "separate LCM URL (another port) for the leg readings; overrides "
                                             "lcm_url_legs of the config");
  app.add_option("--realtime-priority", rt_priority,
                 "SCHED_FIFO priority of the receive thread and the workers (0 = normal); overrides realtime.* of the config")
      ->check(CLI::Range(0, 99));
  bool start = false, replay_resume = false, no_progress = false, measure_all = false;
  std::string session_dir, resume_dir, params_path, schedule_path, out_dir, out_log;
  std::vector<std::string> replay_logs;
  app.add_flag("--start", start, "start the schedule at once (else on a START command; calibration.start in the config)");
  app.add_option("--schedule", schedule_path, "schedule file (stewart schedule generate); overrides calibration.schedule");
  app.add_option("--session", session_dir, "session directory for the journal and results "
                                           "(default: calibration.session_root/cal-<UTC time>)");
  app.add_option("--resume", resume_dir, "continue the session in this directory (its journal) where it stopped; "
                                         "with --replay: continue the replay's journal(s) in DIR");
  app.add_option("--params", params_path, "start with these (previously identified) parameters: a geometry YAML");
  app.add_option("--replay", replay_logs, "reprocess these LCM logs (no network) instead of running live");
  app.add_option("--out", out_dir, "replay: output directory (one log: the session; several: one folder per log)");
  app.add_option("--out-log", out_log, "replay: also write the outputs (poses, schedule, parameters) into this LCM log");
  app.add_flag("--no-progress", no_progress, "replay: no progress lines on stderr");
  app.add_flag("--measure-all", measure_all, "replay: measure every pair (not only the ones the schedule needs)");
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : kConfig;
  }
  // Memory stays flat (DESIGN.md, real-time path): LCM reassembles every large message in a
  // fresh malloc() buffer. Keeping such buffers on the heap (mmap threshold above the largest
  // message, no trimming) lets every message reuse the same resident pages: RSS flat to 0.00 MiB
  // over 60 s at 20 Hz and no page faults per message (p50 6.5 ms instead of 10.4 ms); mmapped
  // buffers (the earlier 512 KiB threshold) made RSS jump by the message in flight (5.6 MiB).
  // Replay (below) keeps the same policy for its log events.
  mallopt(M_MMAP_THRESHOLD, 256 * 1024 * 1024);
  mallopt(M_TRIM_THRESHOLD, 512 * 1024 * 1024);
  mallopt(M_ARENA_MAX, 2);
  // Logs on stderr; stdout carries only results (the replay's summary lines).
  spdlog::set_default_logger(spdlog::stderr_color_mt("stewart-calibd"));
  spdlog::set_level(spdlog::level::from_str(log_level));
  spdlog::set_pattern("%Y-%m-%dT%H:%M:%S.%e %^%l%$ stewart-calibd: %v");
  // Unknown / duplicate keys of the other YAML files (platform, schedule, layout, stereo rig, bb_T_ee) in the
  // daemon's log, like rig.yaml's start-up remarks.
  stewart::yaml::setWarningSink([](const std::string& m) { spdlog::warn("{}", m); });

  try {
    stewart::daemon::DaemonConfig cfg = stewart::daemon::loadDaemonConfig(config_path);
    if (!lcm_url.empty()) cfg.lcm_url = lcm_url;
    if (!legs_url.empty()) cfg.legs_lcm_url = legs_url;
    if (rt_priority >= 0) cfg.receive_priority = cfg.worker_priority = rt_priority;

    // The calibration loop ([D2]) when a schedule is configured.
    if (!schedule_path.empty()) cfg.calibration.schedule_path = schedule_path;
    if (start) cfg.calibration.autostart = true;
    const bool replay = !replay_logs.empty();
    if (replay && !resume_dir.empty()) {  // replay --resume DIR: continue the journal(s) in DIR
      if (out_dir.empty()) out_dir = resume_dir;
      replay_resume = true;
    }
    if (replay && out_dir.empty()) {
      spdlog::error("--replay needs --out DIR (where the session files go)");
      return kConfig;
    }
    if (!cfg.calibration.schedule_path && (start || replay || !resume_dir.empty())) {
      spdlog::error("{}: calibration.schedule: not set — name a schedule file (stewart schedule generate) in the config "
                    "or with --schedule",
                    cfg.source);
      return kConfig;
    }
    std::optional<stewart::daemon::CalibrationSetup> setup;
    if (cfg.calibration.schedule_path) {
      stewart::daemon::CalibrationSetup s;
      s.channels = cfg.channels;
      s.nominal = cfg.platform;
      s.current = params_path.empty() ? cfg.platform : stewart::loadGeometry(params_path);
      s.params_source = params_path.empty() ? cfg.platform_path : params_path;
      s.params_identified = !params_path.empty();
      s.schedule_path = *cfg.calibration.schedule_path;
      s.schedule = stewart::loadSchedule(s.schedule_path);
      s.config = cfg.calibration;
      s.status_period_us = cfg.status_period_us;
      if (replay) {
        s.session_dir = out_dir;  // per log: runReplay
      } else if (!resume_dir.empty()) {
        s.session_dir = resume_dir;
        s.resume = true;
        s.config.autostart = true;
      } else {
        s.session_dir = !session_dir.empty() ? session_dir
                                             : cfg.calibration.session_root + "/" +
                                                   stewart::daemon::calibrationIdFor(stewart::daemon::wallMicros());
      }
      spdlog::info("schedule {}: {} calibration + {} validation poses; session {}; parameters from {}", s.schedule_path,
                   s.schedule.calibration.size(), s.schedule.validation.size(), s.session_dir, s.params_source);
      setup = s;
    }

    // What a stage learns once (bb_T_ee) is kept in the session and read back on --resume. Replay of
    // several logs: one session per log, nothing kept across them.
    stewart::daemon::StageSession stage_session;
    if (setup && (!replay || replay_logs.size() == 1)) stage_session = {setup->session_dir, replay ? replay_resume : setup->resume};
    const auto factory = stewart::daemon::makeStageFactory(cfg, stage_session);

    if (replay) {
      stewart::daemon::ReplayOptions ro;
      ro.logs = replay_logs;
      ro.out_dir = out_dir;
      if (!out_log.empty()) ro.out_log = out_log;
      ro.progress = !no_progress;
      ro.resume = replay_resume;
      ro.measure_all = measure_all;
      const auto results = stewart::daemon::runReplay(cfg, *setup, factory, ro);
      int failed = 0;
      for (const auto& r : results) failed += r.ok ? 0 : 1;
      if (failed) spdlog::error("{} of {} logs failed (reasons above)", failed, results.size());
      return failed ? kReplayFailed : kStopped;
    }

    struct sigaction sa {};
    sa.sa_handler = onSignal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);

    lcm::LCM lcm(cfg.lcm_url);
    if (!lcm.good()) {
      spdlog::error("cannot open LCM with URL '{}': check the URL; for udpm the multicast route "
                    "(ip route add 224.0.0.0/4 dev IFACE) — or run inside scripts/netns-run", cfg.lcm_url);
      return kLcmOpen;
    }
    std::unique_ptr<lcm::LCM> legs_lcm;
    if (cfg.legs_lcm_url) {
      legs_lcm = std::make_unique<lcm::LCM>(*cfg.legs_lcm_url);
      if (!legs_lcm->good()) {
        spdlog::error("cannot open LCM with the legs URL '{}': check the URL (another port than lcm_url)",
                      *cfg.legs_lcm_url);
        return kLcmOpen;
      }
    }
    spdlog::info("config {}; platform {}; LCM {}", cfg.source, cfg.platform_path, cfg.lcm_url);
    std::unique_ptr<stewart::daemon::LcmOut> out;
    std::unique_ptr<stewart::daemon::CalibrationLoop> loop;
    if (setup) {
      out = std::make_unique<stewart::daemon::LcmOut>(lcm);
      loop = std::make_unique<stewart::daemon::CalibrationLoop>(*setup, *out);
      const std::string err = loop->open();
      if (!err.empty()) {
        spdlog::error("session: {}", err);
        return kConfig;
      }
    }
    stewart::daemon::Daemon daemon(cfg, lcm, factory, legs_lcm.get(), loop.get());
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
  } catch (const stewart::ConfigError& e) {
    spdlog::error("configuration: {}", e.what());
    return kConfig;
  } catch (const std::exception& e) {
    spdlog::error("internal error: {}", e.what());
    return kInternal;
  }
}
