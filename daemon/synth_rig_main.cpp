// stewart-synth-rig: publishes a synthetic rig (leg readings + rendered stereo
// pairs of the dots + truth) for the daemon's integration test, benchmark and demos.
//   stewart-synth-rig --config config/rig.yaml [--lcm-url URL] [--images-hz 20] [--duration 5] …
// Exit codes: 0 done, 2 bad command line or configuration, 3 LCM could not be opened.
#include "daemon/config.hpp"
#include "daemon/synth_publisher.hpp"
#include "common/config_error.hpp"

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <csignal>
#include <memory>

namespace {
std::atomic<bool> g_stop{false};
extern "C" void onSignal(int) { g_stop.store(true); }
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"stewart-synth-rig: synthetic legs + rendered stereo pairs of known poses on LCM"};
  std::string config_path, lcm_url, legs_url;
  stewart::daemon::SynthOptions o;
  app.add_option("--config", config_path, "the daemon's configuration (rig, channels, cameras)")->required();
  app.add_option("--lcm-url", lcm_url, "LCM URL (default: the config's lcm_url)");
  app.add_option("--lcm-url-legs", legs_url, "LCM URL of the leg readings (default: the config's lcm_url_legs, else --lcm-url)");
  app.add_option("--images-hz", o.images_hz, "stereo pairs per second")->check(CLI::Range(0.1, 1000.0));
  app.add_option("--legs-hz", o.legs_hz, "leg readings per second")->check(CLI::Range(0.1, 10000.0));
  app.add_option("--duration", o.duration_s, "seconds of good data")->check(CLI::Range(0.0, 1e6));
  app.add_option("--seed", o.seed, "trajectory and noise seed");
  app.add_option("--amplitude-mm", o.amplitude_mm, "trajectory amplitude per axis (mm)");
  app.add_option("--amplitude-deg", o.amplitude_deg, "trajectory amplitude per angle (deg)");
  app.add_option("--format", o.format, "pixel payload")->check(CLI::IsMember({"GRAY", "BGR", "RGB", "MJPEG", "PNG"}));
  app.add_option("--prerender", o.prerender, "render N pairs once and cycle (benchmarks)");
  app.add_flag("--bad-inputs", o.bad_inputs, "inject every bad input of issue [D1] once, a camera pause and a flood");
  app.add_option("--truth-channel", o.truth_channel, "channel of the true poses");
  CLI11_PARSE(app, argc, argv);
  spdlog::set_pattern("%Y-%m-%dT%H:%M:%S.%e %^%l%$ stewart-synth-rig: %v");
  try {
    stewart::daemon::DaemonConfig cfg = stewart::daemon::loadDaemonConfig(config_path);
    if (!lcm_url.empty()) cfg.lcm_url = lcm_url;
    if (!legs_url.empty()) cfg.legs_lcm_url = legs_url;
    std::signal(SIGINT, onSignal);
    std::signal(SIGTERM, onSignal);
    lcm::LCM lcm(cfg.lcm_url);
    if (!lcm.good()) {
      spdlog::error("cannot open LCM with URL '{}' (run udpm inside scripts/netns-run)", cfg.lcm_url);
      return 3;
    }
    std::unique_ptr<lcm::LCM> legs;
    if (cfg.legs_lcm_url) {
      legs = std::make_unique<lcm::LCM>(*cfg.legs_lcm_url);
      if (!legs->good()) {
        spdlog::error("cannot open LCM with the legs URL '{}'", *cfg.legs_lcm_url);
        return 3;
      }
    }
    const auto s = stewart::daemon::runSynthPublisher(cfg, o, lcm, g_stop, legs.get());
    spdlog::info("published {} pairs ({:.1f} Hz), {} leg readings, {} bad inputs", s.pairs, s.achieved_hz, s.legs, s.bad);
    return 0;
  } catch (const stewart::ConfigError& e) {
    spdlog::error("configuration: {}", e.what());
    return 2;
  }
}
