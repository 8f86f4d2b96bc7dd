// Accuracy metrics of §5: dP and dΦ (Eq. 20) and the statistics of Table 4.
#pragma once

#include "kinematics/pose.hpp"

#include <vector>

namespace stewart {

/// Eq. 20: dP = √(δx² + δy² + δz²) (mm), dΦ = √(δα² + δβ² + δγ²) (rad).
struct PoseError {
  double dP = 0;
  double dPhi = 0;
};
PoseError poseError(const Pose& a, const Pose& b);

/// Max and mean of dP and dΦ over a pose set (one column of Table 4).
struct ErrorStats {
  int n = 0;
  double mean_mm = 0, max_mm = 0, rms_mm = 0;
  double mean_deg = 0, max_deg = 0, rms_deg = 0;
};
ErrorStats errorStats(const std::vector<PoseError>& errors);

/// Table 4: before / after calibration and the improvement in percent,
/// improvement = (before − after) / before · 100.
struct AccuracyTable {
  ErrorStats before, after;
  double improvement_mean_position_pct() const;
  double improvement_max_position_pct() const;
  double improvement_mean_orientation_pct() const;
  double improvement_max_orientation_pct() const;
};

/// Fixed-width text of Table 4.
std::string formatTable4(const AccuracyTable& t);

/// Table 2 (repeatability, §5): the largest dP and dΦ of repeated
/// measurements of one commanded pose from their mean.
struct Repeatability {
  int n = 0;
  Pose mean;
  double max_dP_mm = 0;
  double max_dPhi_rad = 0;
};
Repeatability repeatability(const std::vector<Pose>& measurements);

}  // namespace stewart
