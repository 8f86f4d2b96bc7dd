// The safety envelope of a bring-up ([P1]): limits a rig engineer sets around the home pose, on top
// of the workspace (joint limits, strokes: kinematics/workspace.hpp). A pose is refused when it lies
// farther from home than max_distance_mm / max_rotation_deg, and a move when its step (from where the
// platform is to the requested pose) exceeds max_step_mm / max_step_deg. The speed limits are not
// checked here: they travel with each request to the controller (stewart.pose_request_t).
// A limit of 0 is "no limit". Angles between orientations are the rotation angle of R_a^T·R_b (Eq. 17).
#pragma once

#include "kinematics/pose.hpp"

#include <string>

namespace stewart {

struct SafetyEnvelope {
  Pose home;                        ///< centre of the envelope (default: the geometry's home pose)
  double max_distance_mm = 0;       ///< |t − t_home|
  double max_rotation_rad = 0;      ///< rotation angle of R_home^T·R
  double max_step_mm = 0;           ///< |t_to − t_from| of one move
  double max_step_rad = 0;          ///< rotation angle of one move
  double max_speed_mm_s = 0;        ///< translational speed of {A} the controller must not exceed
  double max_angular_speed_rad_s = 0;
  /// Whether any limit is set (a configuration without one gets a start-up warning).
  bool limited() const {
    return max_distance_mm > 0 || max_rotation_rad > 0 || max_step_mm > 0 || max_step_rad > 0 ||
           max_speed_mm_s > 0 || max_angular_speed_rad_s > 0;
  }
};

/// Rotation angle between two orientations (rad, 0 … π).
double rotationBetween(const Pose& a, const Pose& b);

struct EnvelopeCheck {
  double distance_mm = 0, rotation_rad = 0;  ///< from home
  double step_mm = 0, step_rad = 0;          ///< from the previous pose
  double move_time_s = 0;                    ///< the step at the speed limits (0 without speed limits)
  std::string reason;                        ///< empty: inside; else the first limit broken, with numbers
  bool ok() const { return reason.empty(); }
};

/// Checks `to` against the envelope and the step from `from` (where the platform is) to `to`.
EnvelopeCheck checkEnvelope(const SafetyEnvelope& env, const Pose& from, const Pose& to);

}  // namespace stewart

namespace stewart::yaml {
struct Ctx;
}

namespace stewart {

/// Reads a `safety:` section (config/rig.yaml; docs/bringup.md): home {t_mm, angles_deg} (default `home`),
/// max_distance_mm, max_rotation_deg, max_step_mm, max_step_deg, max_speed_mm_s, max_angular_speed_deg_s
/// (each ≥ 0, 0 = no limit). Throws ConfigError("file:line: safety.key: …").
SafetyEnvelope safetyEnvelopeFromYaml(const yaml::Ctx& section, const Pose& home);

}  // namespace stewart
