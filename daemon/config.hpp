// The configuration of stewart-calibd (config/rig.yaml, documented in
// daemon/README.md). Loading throws ConfigError("file:line: key: what — what to do").
#pragma once

#include "daemon/calibration/calibration_job.hpp"
#include "daemon/schedule/passive_capture.hpp"
#include "daemon/schedule/schedule_runner.hpp"
#include "kinematics/geometry.hpp"
#include "vision/stereo/stereo_pose_options.hpp"

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace stewart::daemon {

enum class InputMode {
  ImagesT,    ///< one bot_core.images_t with LEFT and RIGHT per pair (default)
  ImagePair,  ///< two bot_core.image_t channels paired by utime
};

struct Channels {
  std::string stereo = "STEWART_STEREO";        ///< bot_core.images_t (ImagesT)
  std::string left = "STEWART_CAM_LEFT";        ///< bot_core.image_t  (ImagePair)
  std::string right = "STEWART_CAM_RIGHT";
  std::string legs = "STEWART_LEGS";            ///< stewart.leg_readings_t
  std::string pose = "STEWART_MEASURED_POSE";   ///< stewart.measured_pose_t
  std::string detections = "STEWART_DETECTIONS";///< stewart.target_detections_t
  std::string status = "STEWART_DAEMON_STATUS"; ///< stewart.daemon_status_t
  std::string pose_request = "STEWART_POSE_REQUEST";        ///< out: stewart.pose_request_t ([D2])
  std::string schedule_status = "STEWART_SCHEDULE_STATUS";  ///< out: stewart.schedule_status_t
  std::string params = "STEWART_KINEMATIC_PARAMS";          ///< out: stewart.kinematic_params_t (latched)
  std::string command = "STEWART_COMMAND";                  ///< in:  stewart.command_t
};

/// A pinhole camera of the stand-in rig: intrinsics (px) and its pose in {bb}
/// given as a position and a point it looks at (OpenCV camera frame: x right,
/// y down, z forward; `up` picks the roll).
struct DotCamera {
  double fx = 4000, fy = 4000, cx = 1023.5, cy = 767.5;
  Vec3 position_mm = Vec3::Zero();
  Vec3 look_at_mm = Vec3::Zero();
  Vec3 up = Vec3(0, 1, 0);
};

/// Stand-in measurement ("dots"): round dots of known positions in {aa} seen by a
/// calibrated pinhole pair (the stand-in rig of stewart-synth-rig; daemon/README.md).
struct DotStageConfig {
  std::array<DotCamera, 2> camera;     ///< LEFT, RIGHT
  std::vector<Vec3> targets_mm;        ///< dot centres in {aa} (target i has id i+1)
  double dot_radius_mm = 6;
  int threshold = 128;                 ///< grey level separating dots from background
  int coarse_factor = 4;               ///< full-frame search on a 1/f downsampled copy
  double match_gate_px = 80;           ///< largest distance to the predicted projection
  int max_blobs = 64;                  ///< per image; more are ignored (and reported)
};

/// The coded-target stage (daemon/coded_target_stage.hpp), `measurement.coded_targets`: the options
/// of vision's "stereo pair → pose" unit, filled by the parser as they are, and the stage's thread.
struct CodedTargetsConfig {
  vision::StereoPoseOptions pose;  ///< bb_T_ee (resolved path; unset: measured online), detector, tracking
  bool parallel_cameras = true;    ///< the two images of a pair detected on two threads
};

struct MeasurementConfig {
  std::string stage = "dots";                ///< dots | coded_targets
  CodedTargetsConfig coded_targets;
  int min_targets = 4;
  /// Lower bound of the per-coordinate σ used for the pose covariance (mm).
  double min_sigma_mm = 0.005;
  DotStageConfig dots;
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
};

struct DaemonConfig {
  std::string source;                  ///< the config file (for messages)
  std::string platform_path;           ///< resolved path of the platform geometry
  Geometry platform;
  std::optional<std::string> stereo_calibration_path;  ///< [V2]; not read by the stand-in stage
  std::optional<std::string> target_layout_path;       ///< [V2]; not read by the stand-in stage
  std::vector<std::string> notes;      ///< start-up remarks (missing optional files, …)

  std::string lcm_url = "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304";
  /// Optional second LCM URL (another port) for the leg readings only, so that a
  /// socket buffer overrun by image fragments cannot take leg readings with it.
  std::optional<std::string> legs_lcm_url;
  Channels channels;

  InputMode input_mode = InputMode::ImagesT;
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
/// to the file's directory.
DaemonConfig loadDaemonConfig(const std::string& path);
DaemonConfig parseDaemonConfig(const std::string& yaml_text, const std::string& name,
                               const std::string& base_dir);

}  // namespace stewart::daemon
