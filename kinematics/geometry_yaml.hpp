// Geometry ⇄ YAML. Format (units in the key names; see config/platforms/README.md):
//
//   name: reference
//   base_joints_mm:      [[x, y, z], … six rows]      # B_i in {B}
//   platform_joints_mm:  [[x, y, z], … six rows]      # A_i in {A}
//   initial_offsets_mm:  [S_1, …, S_6]                 # leg length at q = 0
//   home: {t_mm: [x, y, z], angles_deg: [alpha, beta, gamma]}
//   limits:                                            # all optional
//     stroke_mm: [q_min, q_max]
//     base_joint_cone_deg: 40
//     platform_joint_cone_deg: 40
//     leg_diameter_mm: 40
//   joint_axes: {base: [[…]×6], platform: [[…]×6]}     # optional, unit vectors
//   metadata: {…}                                      # optional, free-form, kept
#pragma once

#include "kinematics/geometry.hpp"
#include "common/yaml_util.hpp"

#include <map>
#include <string>

namespace stewart {

/// Loads a geometry; throws ConfigError("file:line: key: what") on any problem. Unknown and
/// duplicate keys are warned through yaml::warn (file:line; `metadata:` is free-form, `truth:` is a
/// truth file's section, read by stewart-sim).
Geometry loadGeometry(const std::string& path);
Geometry parseGeometry(const std::string& yaml_text, const std::string& name);
/// The geometry keys of a document that holds more (a truth file): no key warnings, the caller
/// reads its own keys and then calls yaml::warnKeys on the whole document.
Geometry geometryFromYaml(const yaml::Ctx& top);

/// YAML text of a geometry (full double precision). `metadata` entries are
/// written under `metadata:` (e.g. source: identified, calibration id).
std::string geometryToYaml(const Geometry& g, const std::map<std::string, std::string>& metadata = {});

/// Writes atomically; returns an empty string or the error.
std::string saveGeometry(const std::string& path, const Geometry& g,
                         const std::map<std::string, std::string>& metadata = {});

}  // namespace stewart
