// Measurement schedule files written by `stewart schedule` and read by the
// daemon: the §3 / Fig. 2 calibration pose set plus a held-out validation set.
//
//   # stewart-calib measurement schedule
//   platform: reference
//   pose_format: [x_mm, y_mm, z_mm, alpha_deg, beta_deg, gamma_deg]   # in {B}
//   calibration_poses:
//     - [x, y, z, alpha, beta, gamma]
//   validation_poses:
//     - [...]
#pragma once

#include "kinematics/pose.hpp"

#include <string>
#include <vector>

namespace stewart {

struct Schedule {
  std::string platform;      ///< name of the geometry it was made for
  std::string generator;     ///< free text: how it was made
  std::vector<Pose> calibration;
  std::vector<Pose> validation;
};

std::string scheduleToYaml(const Schedule& s);
/// CSV: index,set,x_mm,…,gamma_deg (legs are added by the caller if wanted).
std::string scheduleToCsv(const Schedule& s);
/// Throws ConfigError(file:line: key: what); unknown and duplicate keys are warned (yaml::warn).
Schedule loadSchedule(const std::string& path);
Schedule parseSchedule(const std::string& text, const std::string& name);

}  // namespace stewart
