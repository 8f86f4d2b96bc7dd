// The configuration of stewart-calibd (config/rig.yaml, documented in
// daemon/README.md). Loading throws ConfigError("file:line: key: what — what to do").
#pragma once

#include "common/rig_wiring.hpp"
#include "daemon/calibration/calibration_job.hpp"
#include "daemon/schedule/passive_capture.hpp"
#include "daemon/schedule/schedule_runner.hpp"
#include "daemon/schedule/watchdog.hpp"
#include "daemon/stage_registry.hpp"
#include "kinematics/geometry.hpp"
#include "vision/stereo/stereo_pose_options.hpp"

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace stewart::daemon {

using stewart::Channels;   // common/rig_wiring.hpp: the channels of rig.yaml, shared with stewart-sim
using stewart::InputMode;

/// The coded-target stage (daemon/coded_target_stage.hpp), `measurement.coded_targets`: the options
/// of vision's "stereo pair → pose" unit, filled by the parser as they are, and the stage's thread.
struct CodedTargetsConfig {
  vision::StereoPoseOptions pose;  ///< bb_T_ee (resolved path; unset: measured online), detector, tracking
  bool parallel_cameras = true;    ///< the two images of a pair detected on two threads
};

struct MeasurementConfig {
  std::string stage = "coded_targets";       ///< coded_targets, or a registered stage (stage_registry.hpp)
  CodedTargetsConfig coded_targets;
  int min_targets = 4;
  /// Lower bound of the per-coordinate σ used for the pose covariance (mm).
  double min_sigma_mm = 0.005;
  StageFactory registered;                   ///< a registered stage's, made by its reader; else empty
};

/// The calibration loop of [D2] (`calibration:` in config/rig.yaml; daemon/README.md).
struct CalibrationConfig {
  std::optional<std::string> schedule_path;  ///< resolved; unset: measurement only (no schedule)
  bool passive = false;                      ///< mode: passive (the controller moves on its own)
  bool autostart = false;                    ///< start: true — as `--start`
  std::string session_root = "sessions";     ///< session directories go here (relative to the working directory)
  ScheduleOptions schedule;
  PassiveOptions passive_options;
  CalibrationOptions identification;
  WatchdogOptions watchdog;                  ///< `safety.watchdog` ([P1]); the envelope is in schedule
};

/// The shared parts (lcm_url, lcm_url_legs, channels, input.mode) come from common/rig_wiring.
struct DaemonConfig : RigWiring {
  std::string source;                  ///< the config file (for messages)
  std::string platform_path;           ///< resolved path of the platform geometry
  Geometry platform;
  std::optional<std::string> stereo_calibration_path;  ///< [V2]; needed by the coded_targets stage
  std::optional<std::string> target_layout_path;       ///< [V2]; needed by the coded_targets stage
  std::vector<std::string> notes;      ///< start-up remarks (missing optional files, …)

  std::int64_t pair_tolerance_us = 2000;
  int width = 2048, height = 1536;     ///< of both cameras (validated against every image)
  int max_bytes_per_pixel = 1;         ///< largest raw pixel the cameras send (GRAY 1, BGR 3)

  int stereo_queue_capacity = 4;
  int workers = 1;
  int leg_buffer_capacity = 8192;
  int lcm_queue_capacity = 4;          ///< messages LCM may hold per subscription
  int calibration_feed_capacity = 1024;  ///< measured pairs waiting for the calibration thread

  std::int64_t camera_silent_us = 1'000'000;
  std::int64_t legs_silent_us = 500'000;
  std::int64_t leg_hold_us = 50'000;   ///< newest leg reading may be this much older than a pair
  std::int64_t status_period_us = 1'000'000;
  bool publish_detections = false;
  /// SCHED_FIFO priority of the receive thread and of the vision workers
  /// (1 … 99; 0 = normal scheduling). Needs CAP_SYS_NICE or an rtprio limit.
  int receive_priority = 0, worker_priority = 0;

  MeasurementConfig measurement;
  CalibrationConfig calibration;
};

/// Loads and validates a configuration. Relative paths inside it are relative
/// to the file's directory. `stages`: the stages measurement.stage may name besides coded_targets.
DaemonConfig loadDaemonConfig(const std::string& path, const StageRegistry& stages = {});
DaemonConfig parseDaemonConfig(const std::string& yaml_text, const std::string& name,
                               const std::string& base_dir, const StageRegistry& stages = {});

}  // namespace stewart::daemon
