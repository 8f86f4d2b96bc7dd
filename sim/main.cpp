// stewart-sim: the simulated rig of [E1] — a platform controller that obeys
// the daemon's pose requests and two cameras that see the coded targets —
// on LCM in real time, or straight into an LCM log on a simulated clock.
//   stewart-sim --config config/rig.yaml --truth truth.yaml [--seed S] [--lcm-url URL]
//   stewart-sim --config config/rig.yaml --truth truth.yaml --log OUT.lcm --schedule S.yaml --dwell-s 1
//   stewart-sim --config config/rig.yaml --write-truth truth.yaml [--seed S]
// Exit codes: 0 done, 2 bad command line or configuration, 3 LCM or log could not be opened,
// 4 refused for network safety. See sim/README.md.
#include "common/config_error.hpp"
#include "common/exit_codes.hpp"
#include "kinematics/geometry_yaml.hpp"
#include "kinematics/schedule_io.hpp"
#include "sim/net_safety.hpp"
#include "sim/simulator.hpp"

#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <csignal>
#include <cstdlib>
#include <random>
#include <sstream>

namespace {
std::atomic<bool> g_stop{false};
extern "C" void onSignal(int) { g_stop.store(true); }

// "x,y,z,a,b,c" (mm, deg) → Pose.
bool parseOffset(const std::string& s, stewart::Pose& p) {
  std::stringstream ss(s);
  double v[6];
  char c = 0;
  for (int i = 0; i < 6; ++i) {
    if (!(ss >> v[i])) return false;
    if (i < 5 && !(ss >> c && c == ',')) return false;
  }
  p.t = stewart::Vec3(v[0], v[1], v[2]);
  p.angles = stewart::Vec3(v[3], v[4], v[5]) * (M_PI / 180.0);
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace stewart;
  CLI::App app{"stewart-sim: simulated Stewart platform controller and stereo cameras (LCM or an LCM log)"};
  std::string config_path, truth_path, write_truth, lcm_url, log_path, schedule_path, bb_offset, aa_offset;
  std::uint64_t seed = 1;
  double images_hz = 0, legs_hz = 0, duration_s = 0, dwell_s = 2.0, survey_s = 0;
  std::optional<double> backlash, scale_ppm, base_sigma, platform_sigma, blur, noise, truth_mean;
  bool no_occlusion = false, no_clutter = false, quiet = false, allow_host = false;
  app.add_option("--config", config_path, "the daemon's configuration (platform, cameras, targets, channels, sim:)")->required();
  app.add_option("--truth", truth_path, "truth file: the real geometry (written by --write-truth)");
  app.add_option("--write-truth", write_truth, "draw the default truth (Table 4-like errors) into FILE and exit");
  app.add_option("--seed", seed, "seed of the truth draw, noise, textures and target errors");
  app.add_option("--truth-mean-mm", truth_mean, "--write-truth: mean position error before calibration (mm)");
  app.add_option("--lcm-url", lcm_url, "LCM URL (default: the config's lcm_url)");
  app.add_option("--log", log_path, "write into this LCM log file on a simulated clock (no network)");
  app.add_option("--images-hz", images_hz, "stereo pairs per second (default sim.images_hz, 20)")->check(CLI::Range(0.1, 200.0));
  app.add_option("--legs-hz", legs_hz, "leg readings per second (default sim.legs_hz, 500)")->check(CLI::Range(1.0, 5000.0));
  app.add_option("--duration-s", duration_s, "stop after this many simulated seconds (0: schedule end or signal)")->check(CLI::Range(0.0, 1e7));
  app.add_option("--schedule", schedule_path, "visit every pose of this schedule (stewart schedule generate) in turn");
  app.add_option("--dwell-s", dwell_s, "seconds at each schedule pose after the actuators stop")->check(CLI::Range(0.0, 1e5));
  app.add_option("--survey-s", survey_s, "the first S seconds without the platform in the images (bb_T_ee survey)")->check(CLI::Range(0.0, 1e5));
  app.add_option("--backlash-mm", backlash, "effect: backlash of every actuator (mm; overrides the truth file)")->check(CLI::Range(0.0, 10.0));
  app.add_option("--actuator-scale-ppm", scale_ppm, "effect: actuator scale errors drawn uniform in +-PPM (overrides the truth file)")->check(CLI::Range(0.0, 1e5));
  app.add_option("--base-target-sigma-mm", base_sigma, "effect: installation error of the base targets (sigma per axis, mm)")->check(CLI::Range(0.0, 10.0));
  app.add_option("--platform-target-sigma-mm", platform_sigma, "effect: installation error of the platform targets (sigma per axis, mm)")->check(CLI::Range(0.0, 10.0));
  app.add_option("--bb-offset", bb_offset, "effect: true B_T_bb = layout's · this offset, \"x,y,z,alpha,beta,gamma\" (mm, deg)");
  app.add_option("--aa-offset", aa_offset, "effect: true A_T_aa = layout's · this offset, \"x,y,z,alpha,beta,gamma\" (mm, deg)");
  app.add_option("--blur-px", blur, "defocus blur sigma (px)")->check(CLI::Range(0.0, 10.0));
  app.add_option("--noise-grey", noise, "sensor noise sigma (grey levels)")->check(CLI::Range(0.0, 50.0));
  app.add_flag("--no-occlusion", no_occlusion, "do not draw the plate and legs; never hide base targets");
  app.add_flag("--no-clutter", no_clutter, "no boxes and screw heads in the background");
  app.add_flag("--allow-host-network", allow_host, "allow udpm (ttl=0) outside scripts/netns-run");
  app.add_flag("--quiet", quiet, "only warnings and the summary");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? exit_code::kOk : exit_code::kBadInput;  // not CLI11's own codes
  }
  // Logs on stderr, as stewart-calibd's.
  spdlog::set_default_logger(spdlog::stderr_color_mt("stewart-sim"));
  spdlog::set_pattern("%Y-%m-%dT%H:%M:%S.%e %^%l%$ stewart-sim: %v");
  if (quiet) spdlog::set_level(spdlog::level::warn);

  try {
    sim::SimConfig cfg = sim::loadSimConfig(config_path);
    const Geometry nominal = loadGeometry(cfg.files.platform);
    if (truth_mean) cfg.truth_mean_position_mm = *truth_mean;

    if (!write_truth.empty()) {
      // δζ is scaled to the mean position error; the orientation error then depends on the draw.
      // Draws are repeated (seed, seed + 1000, …: still deterministic) until the mean orientation
      // error is inside sim.truth_mean_orientation_deg (Table 4: 0.2–0.35°), at most 100 times.
      sim::TruthOptions to;
      to.target_mean_position_mm = cfg.truth_mean_position_mm;
      ErrorStats before;
      sim::Truth t;
      int tries = 0;
      for (; tries < 100; ++tries) {
        to.seed = seed + 1000 * static_cast<std::uint64_t>(tries);
        t = sim::drawTruth(nominal, to, &before);
        if (before.mean_deg >= cfg.truth_mean_orientation_deg[0] && before.mean_deg <= cfg.truth_mean_orientation_deg[1]) break;
      }
      if (tries == 100) spdlog::warn("no draw within the orientation range after 100 tries; keeping the last");
      std::mt19937_64 rng(seed ^ 0xac7ULL);
      std::uniform_real_distribution<double> u(-1, 1);
      if (scale_ppm)
        for (auto& s : t.effects.actuator_scale) s = 1.0 + *scale_ppm * 1e-6 * u(rng);
      if (backlash) t.effects.backlash_mm = *backlash;
      const std::string err = sim::saveTruth(write_truth, t);
      if (!err.empty()) {
        spdlog::error("{}", err);
        return exit_code::kBadInput;
      }
      spdlog::warn("truth written to {} (seed {}, draw {}): before calibration mean {:.3f} mm / max {:.3f} mm, mean {:.3f} deg / max {:.3f} deg",
                   write_truth, seed, to.seed, before.mean_mm, before.max_mm, before.mean_deg, before.max_deg);
      return exit_code::kOk;
    }
    if (log_path.empty()) {  // network safety first, before any work
      const sim::NetFacts facts = sim::readNetFacts();
      std::string refusal = sim::networkRefusal(lcm_url.empty() ? cfg.lcm_url : lcm_url, allow_host, facts);
      if (refusal.empty() && cfg.legs_lcm_url && lcm_url.empty()) refusal = sim::networkRefusal(*cfg.legs_lcm_url, allow_host, facts);
      if (!refusal.empty()) {
        spdlog::error("{}", refusal);
        return exit_code::kLcmUnavailable;  // refused for network safety
      }
    }
    if (truth_path.empty()) {
      spdlog::error("--truth FILE is required (make one with --write-truth FILE)");
      return exit_code::kBadInput;
    }
    sim::Truth truth = sim::loadTruth(truth_path, nominal);
    if (backlash) truth.effects.backlash_mm = *backlash;
    if (scale_ppm) {
      std::mt19937_64 rng(seed ^ 0xac7ULL);
      std::uniform_real_distribution<double> u(-1, 1);
      for (auto& s : truth.effects.actuator_scale) s = 1.0 + *scale_ppm * 1e-6 * u(rng);
    }
    if (images_hz > 0) cfg.images_hz = images_hz;
    if (legs_hz > 0) cfg.legs_hz = legs_hz;
    if (base_sigma) cfg.effects.base_target_sigma_mm = *base_sigma;
    if (platform_sigma) cfg.effects.platform_target_sigma_mm = *platform_sigma;
    if (!bb_offset.empty() && !parseOffset(bb_offset, cfg.effects.bb_offset)) {
      spdlog::error("--bb-offset: expected \"x,y,z,alpha,beta,gamma\" (mm, deg), got '{}'", bb_offset);
      return exit_code::kBadInput;
    }
    if (!aa_offset.empty() && !parseOffset(aa_offset, cfg.effects.aa_offset)) {
      spdlog::error("--aa-offset: expected \"x,y,z,alpha,beta,gamma\" (mm, deg), got '{}'", aa_offset);
      return exit_code::kBadInput;
    }
    if (blur) cfg.render.blur_sigma_px = *blur;
    if (noise) cfg.render.noise_sigma = *noise;
    if (no_occlusion) cfg.render.occlusion = false;
    if (no_clutter) cfg.render.clutter = false;

    Schedule schedule;
    sim::RunOptions ro;
    ro.duration_s = duration_s;
    ro.dwell_s = dwell_s;
    ro.survey_s = survey_s;
    ro.quiet = quiet;
    if (!schedule_path.empty()) {
      schedule = loadSchedule(schedule_path);
      ro.schedule = &schedule;
    }
    if (!log_path.empty() && duration_s <= 0 && schedule_path.empty()) {
      spdlog::error("--log needs --duration-s or --schedule (nothing else would stop it)");
      return exit_code::kBadInput;
    }

    struct sigaction sa {};
    sa.sa_handler = onSignal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);

    spdlog::info("config {}; truth {}; seed {}; rendering the static scene", cfg.source, truth_path, seed);
    sim::Simulator simulator(cfg, nominal, truth, seed);
    std::unique_ptr<sim::Transport> out;
    std::string err;
    if (!log_path.empty()) {
      out = sim::makeLogTransport(log_path, &err);
    } else {
      const std::string url = lcm_url.empty() ? cfg.lcm_url : lcm_url;
      out = sim::makeLcmTransport(url, lcm_url.empty() ? cfg.legs_lcm_url : std::nullopt, cfg.channels.legs, cfg.channels.pose_request,
                                  [&](const void* d, int n) { simulator.onPoseRequestMessage(d, n); }, &err);
    }
    if (!out) {
      spdlog::error("{}", err);
      return exit_code::kLcmUnavailable;
    }
    spdlog::info("{} at {:.1f} Hz pairs / {:.0f} Hz legs", log_path.empty() ? "live" : "writing " + log_path, cfg.images_hz,
                 cfg.legs_hz);
    const sim::RunStats s = simulator.run(*out, ro, g_stop);
    spdlog::warn("stopped by {} after {:.2f} s simulated ({:.2f} s wall): {} pairs ({} dropped while rendering), {} leg "
                 "readings, {} poses visited, {} requests ({} refused); rendering {:.1f} ms per pair (max {:.1f})",
                 s.stopped_by, s.sim_seconds, s.wall_seconds, s.pairs, s.dropped, s.legs, s.poses_visited, s.requests,
                 s.refused, s.render_ms_mean, s.render_ms_max);
    return exit_code::kOk;
  } catch (const ConfigError& e) {
    spdlog::error("configuration: {}", e.what());
    return exit_code::kBadInput;
  } catch (const std::exception& e) {
    spdlog::error("internal error: {}", e.what());
    return exit_code::kInternal;
  }
}
