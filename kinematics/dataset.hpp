// Measurement datasets for `stewart identify`: CSV, one sample per row.
//
//   # comments and blank lines are ignored
//   q1_mm,q2_mm,q3_mm,q4_mm,q5_mm,q6_mm,x_mm,y_mm,z_mm,alpha_deg,beta_deg,gamma_deg[,set][,sigma_pos_mm,sigma_ang_deg]
//
// Angles may be given as alpha_rad, beta_rad, gamma_rad instead. Column order
// is free; the header names them. `set` is "calibration" (default) or
// "validation". sigma_* give a per-sample diagonal covariance.
#pragma once

#include "kinematics/identification.hpp"

#include <string>
#include <vector>

namespace stewart {

struct Dataset {
  std::vector<Sample> calibration;
  std::vector<Sample> validation;
};

/// Parses a dataset; throws ConfigError("file:line: column: what") on any
/// malformed row (no partial results).
Dataset loadDataset(const std::string& path);
Dataset parseDataset(const std::string& text, const std::string& name);

/// CSV text of samples (angles in degrees) in the format above.
std::string datasetToCsv(const Dataset& d);

}  // namespace stewart
