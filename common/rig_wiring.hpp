// The parts of rig.yaml that every process of one rig reads alike — stewart-calibd, stewart-sim and the test rig:
// the LCM URLs, the channel names and the image input layout. One reader, one set of defaults, so that a
// daemon and a simulator started on one rig.yaml always meet on the same URL and channels.
#pragma once

#include "common/yaml_util.hpp"

#include <optional>
#include <string>

namespace stewart {

enum class InputMode {
  ImagesT,    ///< one bot_core.images_t with LEFT and RIGHT per pair (default)
  ImagePair,  ///< two bot_core.image_t channels paired by utime
  Detections, ///< one stewart.stereo_detections_t per pair (the detect role's output; calibration daemon only)
};

struct Channels {
  std::string stereo = "STEWART_STEREO";        ///< bot_core.images_t (ImagesT)
  std::string left = "STEWART_CAM_LEFT";        ///< bot_core.image_t  (ImagePair)
  std::string right = "STEWART_CAM_RIGHT";
  std::string legs = "STEWART_LEGS";            ///< stewart.leg_readings_t
  std::string pose = "STEWART_MEASURED_POSE";   ///< stewart.measured_pose_t
  std::string detections = "STEWART_DETECTIONS";///< stewart.stereo_detections_t (detect role → daemon)
  std::string detect_status = "STEWART_DETECT_STATUS";  ///< stewart.daemon_status_t of the detect role
  std::string status = "STEWART_DAEMON_STATUS"; ///< stewart.daemon_status_t
  std::string pose_request = "STEWART_POSE_REQUEST";        ///< stewart.pose_request_t (daemon → controller)
  std::string schedule_status = "STEWART_SCHEDULE_STATUS";  ///< stewart.schedule_status_t
  std::string params = "STEWART_KINEMATIC_PARAMS";          ///< stewart.kinematic_params_t (latched)
  std::string command = "STEWART_COMMAND";                  ///< stewart.command_t (operator → daemon)
};

/// The default LCM URL: multicast that never leaves the host (ttl=0), with a 4 MiB receive buffer for the
/// fragments of a stereo pair.
inline constexpr const char* kDefaultLcmUrl = "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304";

struct RigWiring {
  std::string lcm_url = kDefaultLcmUrl;
  /// Optional second LCM URL (another port) for the leg readings only, so that a socket buffer overrun by
  /// image fragments cannot take leg readings with it.
  std::optional<std::string> legs_lcm_url;
  Channels channels;
  /// What the calibration daemon measures from (`input.mode`).
  InputMode input_mode = InputMode::ImagesT;
  /// How the cameras send their images (ImagesT or ImagePair): `input.mode` unless that is detections, then
  /// `input.images` (default images_t). The simulator and the detect role use it.
  InputMode image_layout = InputMode::ImagesT;
};

/// Reads `lcm_url`, `lcm_url_legs`, `channels:`, `input.mode` and `input.images` of a rig.yaml root (other keys are left to
/// the caller). Throws ConfigError (file:line: key: what) for a wrong value.
RigWiring readRigWiring(const yaml::Ctx& root);

}  // namespace stewart
