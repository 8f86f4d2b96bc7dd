#include "daemon/config.hpp"

#include "kinematics/error_model.hpp"

#include "vision/targets/detector.hpp"

#include "kinematics/geometry_yaml.hpp"
#include "kinematics/safety_envelope.hpp"
#include "common/yaml_util.hpp"

#include <filesystem>

namespace stewart::daemon {

namespace fs = std::filesystem;

namespace {

std::string resolve(const std::string& base_dir, const std::string& p) {
  const fs::path path(p);
  return path.is_absolute() ? p : (fs::path(base_dir) / path).lexically_normal().string();
}

std::int64_t positiveInt(const yaml::Ctx& c, double lo, double hi) {
  const double v = c.number();
  if (!(v >= lo && v <= hi) || v != static_cast<double>(static_cast<std::int64_t>(v)))
    c.fail("must be an integer in [" + std::to_string(static_cast<std::int64_t>(lo)) + ", " +
           std::to_string(static_cast<std::int64_t>(hi)) + "], got " + std::to_string(v));
  return static_cast<std::int64_t>(v);
}

std::int64_t intOr(const yaml::Ctx& c, const std::string& k, std::int64_t fallback, double lo, double hi) {
  return c.has(k) ? positiveInt(c.child(k), lo, hi) : fallback;
}

std::string stringOr(const yaml::Ctx& c, const std::string& k, const std::string& fallback) {
  if (!c.has(k)) return fallback;
  const std::string s = c.child(k).string();
  if (s.empty()) c.child(k).fail("must not be empty");
  return s;
}

/// Optional file key: returns the resolved path when it exists; otherwise
/// records a note saying what is missing (these files come with [V2]).
std::optional<std::string> optionalFile(const yaml::Ctx& c, const std::string& k, const std::string& base,
                                        std::vector<std::string>& notes) {
  if (!c.has(k)) {
    notes.push_back(c.file + ": " + k + ": not set — the coded_targets measurement stage will need it");
    return std::nullopt;
  }
  const std::string p = resolve(base, c.child(k).string());
  if (!fs::exists(p)) {
    const yaml::Ctx f = c.child(k);
    notes.push_back(f.file + ":" + std::to_string(f.line()) + ": " + f.key + ": " + p +
                    " does not exist (yet) — ignored; the coded_targets measurement stage will need it");
    return std::nullopt;
  }
  return p;
}

double positiveNumber(const yaml::Ctx& c, const std::string& k, double fallback) {
  if (!c.has(k)) return fallback;
  const double v = c.child(k).number();
  if (!(v > 0)) c.child(k).fail("must be positive");
  return v;
}

double nonNegativeOr(const yaml::Ctx& c, const std::string& k, double fallback) {
  if (!c.has(k)) return fallback;
  const double v = c.child(k).number();
  if (!(v >= 0 && v < 1e6)) c.child(k).fail("must be 0 (off) or a number of seconds below 1e6");
  return v;
}

/// [E2] calibration.measurement_timeout_s when the file does not say: the hold before the first request.
constexpr double kDefaultMeasurementTimeoutS = 120;

bool boolOr(const yaml::Ctx& c, const std::string& k, bool fallback) {
  if (!c.has(k)) return fallback;
  try {
    return c.child(k).node.as<bool>();
  } catch (const YAML::Exception&) {
    c.child(k).fail("must be true or false");
  }
  return fallback;
}

void parseCalibration(const yaml::Ctx& c, const std::string& base, CalibrationConfig& k) {
  if (c.has("schedule")) {
    const std::string p = resolve(base, c.child("schedule").string());
    if (!fs::exists(p))
      c.child("schedule").fail(p + " does not exist — write one with `stewart schedule generate` or fix the path");
    k.schedule_path = p;
  }
  const std::string mode = stringOr(c, "mode", "active");
  if (mode != "active" && mode != "passive")
    c.child("mode").fail("must be active (the daemon requests each pose) or passive (dwells are detected), got '" +
                         mode + "'");
  k.passive = mode == "passive";
  k.autostart = boolOr(c, "start", k.autostart);
  k.session_root = stringOr(c, "session_root", k.session_root);
  ScheduleOptions& o = k.schedule;
  o.leg_tolerance_mm = positiveNumber(c, "leg_tolerance_mm", o.leg_tolerance_mm);
  o.leg_steady_mm = positiveNumber(c, "leg_steady_mm", o.leg_steady_mm);
  o.pose_steady_mm = positiveNumber(c, "pose_steady_mm", o.pose_steady_mm);
  o.pose_steady_rad = positiveNumber(c, "pose_steady_deg", o.pose_steady_rad * 180.0 / M_PI) * M_PI / 180.0;
  o.steady_us = intOr(c, "steady_ms", o.steady_us / 1000, 1, 6e5) * 1000;
  o.capture_frames = static_cast<int>(intOr(c, "capture_frames", o.capture_frames, 1, 10000));
  o.move_timeout_us = static_cast<std::int64_t>(positiveNumber(c, "move_timeout_s", o.move_timeout_us * 1e-6) * 1e6);
  o.settle_timeout_us = static_cast<std::int64_t>(positiveNumber(c, "settle_timeout_s", o.settle_timeout_us * 1e-6) * 1e6);
  o.capture_timeout_us = static_cast<std::int64_t>(positiveNumber(c, "capture_timeout_s", o.capture_timeout_us * 1e-6) * 1e6);
  o.min_poses = static_cast<int>(intOr(c, "min_poses", o.min_poses, 7, 100000));
  o.request_repeat_us = static_cast<std::int64_t>(nonNegativeOr(c, "request_repeat_s", o.request_repeat_us * 1e-6) * 1e6);
  o.measurement_timeout_us = static_cast<std::int64_t>(
      nonNegativeOr(c, "measurement_timeout_s", kDefaultMeasurementTimeoutS) * 1e6);
  PassiveOptions& p = k.passive_options;
  p.leg_steady_mm = o.leg_steady_mm;
  p.capture_frames = o.capture_frames;
  p.steady_us = intOr(c, "dwell_ms", p.steady_us / 1000, 1, 6e5) * 1000;
  p.match_position_mm = positiveNumber(c, "match_position_mm", p.match_position_mm);
  p.match_orientation_rad = positiveNumber(c, "match_orientation_deg", p.match_orientation_rad * 180.0 / M_PI) * M_PI / 180.0;
  k.identification.holdout_every = static_cast<int>(intOr(c, "holdout_every", k.identification.holdout_every, 0, 1000));
  k.identification.min_validation = static_cast<int>(intOr(c, "min_validation_poses", k.identification.min_validation, 0, 100000));
  k.identification.min_validation_fraction =
      positiveNumber(c, "min_validation_fraction", k.identification.min_validation_fraction);
  if (k.identification.min_validation_fraction > 1)
    c.child("min_validation_fraction").fail("a fraction of the schedule's validation poses: between 0 and 1");
  k.identification.identification.max_iterations =
      static_cast<int>(intOr(c, "max_iterations", k.identification.identification.max_iterations, 1, 1000));
  k.identification.identification.weight_by_covariance =
      boolOr(c, "weight_by_covariance", k.identification.identification.weight_by_covariance);
  // [K2] the estimator: error model, robust loss, prior (kinematics/README.md).
  IdentificationOptions& io = k.identification.identification;
  io.model = stringOr(c, "model", io.model);
  ErrorModel em;
  std::string why;
  if (!makeErrorModel(io.model, em, &why)) c.child("model").fail(why);
  if (c.has("robust") && !parseRobustLoss(c.child("robust").string(), io.robust))
    c.child("robust").fail("must be huber, cauchy or none");
  if (c.has("prior_mm")) {
    io.prior_sigma_mm = c.child("prior_mm").number();
    if (!(io.prior_sigma_mm >= 0)) c.child("prior_mm").fail("the prior's sigma (mm): >= 0 (0: no prior)");
  }
}

/// `safety:` ([P1], docs/bringup.md): the envelope every requested pose is checked against, the
/// operator gate and the watchdog. Without it: no envelope (a start-up note says so when a schedule drives).
void parseSafety(const yaml::Ctx& root, DaemonConfig& cfg) {
  ScheduleOptions& o = cfg.calibration.schedule;
  o.envelope.home = cfg.platform.home;
  if (!root.has("safety")) {
    if (cfg.calibration.schedule_path && !cfg.calibration.passive)
      cfg.notes.push_back(root.file + ": safety: not set — no safety envelope: any pose of the workspace may be "
                          "requested (docs/bringup.md, \"Safety envelope\")");
    return;
  }
  const yaml::Ctx c = root.child("safety");
  o.envelope = safetyEnvelopeFromYaml(c, cfg.platform.home);
  o.confirm_each = boolOr(c, "confirm_each", o.confirm_each);
  if (c.has("watchdog")) {
    const yaml::Ctx w = c.child("watchdog");
    WatchdogOptions& wd = cfg.calibration.watchdog;
    wd.legs_silent_us = intOr(w, "legs_silent_ms", wd.legs_silent_us / 1000, 0, 3.6e6) * 1000;
    wd.cameras_silent_us = intOr(w, "cameras_silent_ms", wd.cameras_silent_us / 1000, 0, 3.6e6) * 1000;
  }
}

/// The real-time path: image input, queues, timeouts, status period, thread priorities.
void parsePipeline(const yaml::Ctx& root, DaemonConfig& cfg) {
  if (root.has("input")) {
    const yaml::Ctx c = root.child("input");
    cfg.pair_tolerance_us = intOr(c, "pair_tolerance_us", cfg.pair_tolerance_us, 0, 1e7);
    cfg.width = static_cast<int>(intOr(c, "width_px", cfg.width, 16, 65536));
    cfg.height = static_cast<int>(intOr(c, "height_px", cfg.height, 16, 65536));
    cfg.max_bytes_per_pixel = static_cast<int>(intOr(c, "max_bytes_per_pixel", cfg.max_bytes_per_pixel, 1, 8));
  }

  if (root.has("queues")) {
    const yaml::Ctx c = root.child("queues");
    cfg.stereo_queue_capacity = static_cast<int>(intOr(c, "stereo_capacity", cfg.stereo_queue_capacity, 1, 64));
    cfg.workers = static_cast<int>(intOr(c, "workers", cfg.workers, 1, 16));
    cfg.leg_buffer_capacity = static_cast<int>(intOr(c, "leg_capacity", cfg.leg_buffer_capacity, 16, 1 << 22));
    cfg.lcm_queue_capacity = static_cast<int>(intOr(c, "lcm_capacity", cfg.lcm_queue_capacity, 1, 1000));
    cfg.calibration_feed_capacity =
        static_cast<int>(intOr(c, "calibration_capacity", cfg.calibration_feed_capacity, 2, 1 << 20));
  }

  if (root.has("timeouts")) {
    const yaml::Ctx c = root.child("timeouts");
    cfg.camera_silent_us = intOr(c, "camera_silent_ms", cfg.camera_silent_us / 1000, 1, 3.6e6) * 1000;
    cfg.legs_silent_us = intOr(c, "legs_silent_ms", cfg.legs_silent_us / 1000, 1, 3.6e6) * 1000;
    cfg.leg_hold_us = intOr(c, "leg_hold_ms", cfg.leg_hold_us / 1000, 0, 3.6e6) * 1000;
  }
  if (root.has("status_period_ms")) cfg.status_period_us = positiveInt(root.child("status_period_ms"), 10, 6e4) * 1000;
  cfg.publish_detections = boolOr(root, "publish_detections", cfg.publish_detections);

  if (root.has("realtime")) {
    const yaml::Ctx c = root.child("realtime");
    cfg.receive_priority = static_cast<int>(intOr(c, "receive_priority", 0, 0, 99));
    cfg.worker_priority = static_cast<int>(intOr(c, "worker_priority", 0, 0, 99));
  }
}

DaemonConfig fromCtx(const yaml::Ctx& root, const std::string& base, const StageRegistry& stages) {
  DaemonConfig cfg;
  cfg.source = root.file;
  if (!root.has("platform")) root.fail("platform: missing — name the platform geometry file (e.g. platforms/reference.yaml)");
  cfg.platform_path = resolve(base, root.child("platform").string());
  if (!fs::exists(cfg.platform_path)) {
    const yaml::Ctx p = root.child("platform");
    p.fail(cfg.platform_path + " does not exist — fix the path (relative to " + base + ")");
  }
  cfg.platform = loadGeometry(cfg.platform_path);
  cfg.stereo_calibration_path = optionalFile(root, "stereo_calibration", base, cfg.notes);
  cfg.target_layout_path = optionalFile(root, "target_layout", base, cfg.notes);

  static_cast<RigWiring&>(cfg) = readRigWiring(root);

  parsePipeline(root, cfg);
  if (root.has("calibration")) parseCalibration(root.child("calibration"), base, cfg.calibration);
  parseSafety(root, cfg);

  if (!root.has("measurement")) root.fail("measurement: missing — configure the measurement stage (see daemon/README.md)");
  const yaml::Ctx m = root.child("measurement");
  cfg.measurement.stage = stringOr(m, "stage", cfg.measurement.stage);
  const std::string& stage = cfg.measurement.stage;
  if (stage != "coded_targets" && stages.count(stage) == 0) {
    std::string others;
    for (const auto& s : stages) others += (others.empty() ? " (or this program's " : ", ") + s.first;
    m.child("stage").fail("unknown measurement stage '" + stage + "' — use coded_targets ([V1] targets + [V2] stereo)" +
                          (others.empty() ? "" : others + ")"));
  }
  cfg.measurement.min_targets = static_cast<int>(intOr(m, "min_targets", cfg.measurement.min_targets, 3, 1000));
  cfg.measurement.min_sigma_mm = m.numberOr("min_sigma_mm", cfg.measurement.min_sigma_mm);
  if (cfg.measurement.stage == "coded_targets") {
    if (!cfg.stereo_calibration_path)
      m.child("stage").fail("coded_targets needs stereo_calibration: an existing stereo file (stewart stereo-calibrate)");
    if (!cfg.target_layout_path)
      m.child("stage").fail("coded_targets needs target_layout: an existing layout file (config/targets/)");
    if (m.has("coded_targets")) {
      const yaml::Ctx c = m.child("coded_targets");
      vision::StereoPoseOptions& ct = cfg.measurement.coded_targets.pose;
      if (c.has("bb_T_ee")) {
        const std::string p = resolve(base, c.child("bb_T_ee").string());
        if (!fs::exists(p)) c.child("bb_T_ee").fail(p + " does not exist — measure it with `stewart survey` or remove the key");
        ct.bb_T_ee_path = p;
      }
      ct.bb_T_ee_frames = static_cast<int>(intOr(c, "bb_T_ee_frames", ct.bb_T_ee_frames, 3, 10000));
      ct.bb_T_ee_covariance_frames =
          static_cast<int>(intOr(c, "bb_T_ee_covariance_frames", ct.bb_T_ee_covariance_frames, 0, 10000));
      if (c.has("polarity")) {
        const auto polarity = vision::targets::parsePolarity(stringOr(c, "polarity", ""));
        if (!polarity) c.child("polarity").fail("must be light, dark or auto");
        ct.polarity = *polarity;
      }
      ct.reference_window = static_cast<int>(intOr(c, "reference_window", ct.reference_window, 1, 256));
      ct.threshold_offset = c.numberOr("threshold_offset", ct.threshold_offset);
      if (!(ct.threshold_offset >= 0 && ct.threshold_offset < 255)) c.child("threshold_offset").fail("must be in [0, 255)");
      ct.min_dot_diameter_px = c.numberOr("min_dot_diameter_px", ct.min_dot_diameter_px);
      cfg.measurement.coded_targets.parallel_cameras =
          boolOr(c, "parallel_cameras", cfg.measurement.coded_targets.parallel_cameras);
      if (c.has("tracking")) {
        const yaml::Ctx t = c.child("tracking");
        ct.tracking_redetect_every =
            static_cast<int>(intOr(t, "redetect_every", ct.tracking_redetect_every, 0, 100000));
      }
      if (!(ct.min_dot_diameter_px >= 0)) c.child("min_dot_diameter_px").fail("must be >= 0");
    }
    return cfg;
  }
  if (!m.has(stage)) m.fail(stage + ": missing — the " + stage + " stage reads its settings there");
  cfg.measurement.registered = stages.at(stage)(m.child(stage), cfg);
  return cfg;
}

/// [D4] input.mode detections: only the coded-target stage measures from another host's detections.
DaemonConfig checkDetectionsInput(const yaml::Ctx& root, DaemonConfig cfg) {
  if (cfg.input_mode == InputMode::Detections && cfg.measurement.stage != "coded_targets")
    root.child("input").child("mode").fail("detections need measurement.stage: coded_targets (stage '" +
                                           cfg.measurement.stage + "' measures images only)");
  return cfg;
}

}  // namespace

/// Keys given twice, and keys this loader does not know (a typo would otherwise be silently
/// ignored), as start-up remarks: the `sim:` section is stewart-sim's; measurement.coded_targets is unused
/// while a registered stage measures.
DaemonConfig withKeyRemarks(const yaml::Ctx& root, DaemonConfig cfg) {
  std::vector<std::string> ignore{"sim"};
  if (cfg.measurement.stage != "coded_targets") ignore.push_back("measurement.coded_targets");
  for (const std::string& w : yaml::duplicateKeys(root)) cfg.notes.push_back(w);
  for (const std::string& w : yaml::unusedKeys(root, ignore)) cfg.notes.push_back(w);
  return cfg;
}

DaemonConfig loadDaemonConfig(const std::string& path, const StageRegistry& stages) {
  const std::string base = fs::path(path).parent_path().string();
  const yaml::Ctx root = yaml::loadFile(path);
  return withKeyRemarks(root, checkDetectionsInput(root, fromCtx(root, base.empty() ? "." : base, stages)));
}

DaemonConfig parseDaemonConfig(const std::string& text, const std::string& name, const std::string& base_dir,
                               const StageRegistry& stages) {
  const yaml::Ctx root = yaml::loadString(text, name);
  return withKeyRemarks(root, checkDetectionsInput(root, fromCtx(root, base_dir, stages)));
}

}  // namespace stewart::daemon
