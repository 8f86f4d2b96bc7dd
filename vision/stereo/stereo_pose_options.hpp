// The options of the "stereo pair → pose" unit (stereo_pose.hpp): what a user
// chooses, read from rig.yaml's measurement.coded_targets by the daemon and set
// by the commands. Kept apart from stereo_pose.hpp so that configuration code
// does not pull in the detector and the tracker.
#pragma once

#include "vision/targets/ring_code.hpp"

#include <optional>
#include <string>

namespace stewart::vision {

struct StereoPoseOptions {
  /// bb_T_ee (Eq. 15) from a file written by `stewart survey` (or kept by a session);
  /// unset: measured online from the first pairs that see {bb} and {ee} (bb_T_ee_frames).
  std::optional<std::string> bb_T_ee_path;
  /// Pairs averaged for the online bb_T_ee; 0: never measured online (the direct chain
  /// through {bb} until the model is given a bb_T_ee).
  int bb_T_ee_frames = 20;
  /// bb_T_ee's covariance is that of a mean of at most this many frames (0: of all of them; measureBbTee).
  int bb_T_ee_covariance_frames = 20;  // = kBbTeeCovarianceFrames (pose_measurement.hpp)
  targets::Polarity polarity = targets::Polarity::Light;  ///< DetectorOptions::polarity
  double threshold_offset = 0;     ///< DetectorOptions::threshold_offset (0: the detector's default)
  double min_dot_diameter_px = 0;  ///< DetectorOptions::min_dot_diameter_px (0: the detector's default)
  int reference_window = 1;        ///< PoseMeasurementModel::reference_window
  /// [V3] tracking: 0 = a full detection of every image; K ≥ 1 = ViSP's vpDot2 follows
  /// the targets, a full detection every K-th pair and at once on a loss.
  int tracking_redetect_every = 0;
};

}  // namespace stewart::vision
