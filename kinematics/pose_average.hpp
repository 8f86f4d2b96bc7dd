// Averaging K measurements of one pose (the daemon's CAPTURING state, [D2]):
// robust outlier rejection (median / MAD per component), the mean pose and
// its covariance. Euler angles are averaged as wrapped differences from a
// reference, which is exact to first order for the small spreads of repeated
// measurements.
#pragma once

#include "kinematics/pose.hpp"

#include <string>
#include <vector>

namespace stewart {

struct PoseAverageOptions {
  /// Reject a measurement when any component lies further than this many
  /// robust standard deviations from the component's median; the robust σ is
  /// 1.4826·MAD, but never below the frames' own σ when covariances are given.
  double reject_sigma = 3.5;
  /// Spread below which a component is not used for rejection (mm, rad): a
  /// perfectly repeatable component would otherwise reject everything.
  double min_spread_mm = 1e-6;
  double min_spread_rad = 1e-9;
  int min_used = 3;
};

struct PoseAverage {
  bool ok = false;
  std::string reason;
  Pose mean;
  /// Sample covariance of one measurement (order x y z α β γ; mm², rad²).
  Mat6 scatter = Mat6::Zero();
  /// Covariance of the mean: scatter / n, or the mean of the per-frame
  /// covariances / n when that is larger (trace), so a sample never claims
  /// more precision than its frames.
  Mat6 covariance = Mat6::Zero();
  int used = 0;
  int rejected = 0;
};

/// Averages `poses` (with optional per-frame covariances, same length).
PoseAverage averagePoses(const std::vector<Pose>& poses, const std::vector<Mat6>* frame_covariances = nullptr,
                         const PoseAverageOptions& opt = {});

}  // namespace stewart
