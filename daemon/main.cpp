// stewart-calibd: the calibration daemon (daemon/README.md).
//   stewart-calibd --config FILE [--lcm-url URL] [--log-level LEVEL]
// Exit codes: 0 stopped by SIGINT/SIGTERM, 1 LCM failed while running,
// 2 bad command line or configuration, 3 LCM could not be opened, 4 internal error.
#include "daemon/config.hpp"
#include "daemon/daemon.hpp"
#include "daemon/stage_factory.hpp"
#include "kinematics/config_error.hpp"

#include <CLI/CLI.hpp>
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

enum Exit : int { kStopped = 0, kLcmFailed = 1, kConfig = 2, kLcmOpen = 3, kInternal = 4 };

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"stewart-calibd: real-time stereo measurement of a Stewart platform (stewart-calib).\n"
               "Exit codes: 0 stopped by SIGINT/SIGTERM, 1 LCM failed while running, 2 bad command line or\n"
               "configuration, 3 LCM could not be opened, 4 internal error."};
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
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : kConfig;
  }
  // Memory stays flat (DESIGN.md, real-time path): LCM reassembles every large message in a
  // fresh malloc() buffer; a fixed mmap threshold (instead of glibc's dynamic one, which
  // moves such buffers onto the heap after the first free) returns them to the system.
  mallopt(M_MMAP_THRESHOLD, 512 * 1024);
  mallopt(M_ARENA_MAX, 2);
  spdlog::set_level(spdlog::level::from_str(log_level));
  spdlog::set_pattern("%Y-%m-%dT%H:%M:%S.%e %^%l%$ stewart-calibd: %v");

  try {
    stewart::daemon::DaemonConfig cfg = stewart::daemon::loadDaemonConfig(config_path);
    if (!lcm_url.empty()) cfg.lcm_url = lcm_url;
    if (!legs_url.empty()) cfg.legs_lcm_url = legs_url;
    if (rt_priority >= 0) cfg.receive_priority = cfg.worker_priority = rt_priority;
    const auto factory = stewart::daemon::makeStageFactory(cfg);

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
    stewart::daemon::Daemon daemon(cfg, lcm, factory, legs_lcm.get());
    daemon.start();
    const bool ok = daemon.receiveLoop(g_stop);
    daemon.shutdown();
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
