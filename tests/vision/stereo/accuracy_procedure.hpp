// The accuracy procedure of acceptance item 2, independent of where the
// detections come from (projected centres now, rendered + detected images later).
#pragma once

#include "reference_scene.hpp"

#include "vision/stereo/metrology.hpp"
#include "vision/stereo/pose_measurement.hpp"

namespace stewart::vision::test {

struct AccuracyFigures {
  /// ASME B89.4.22 (30 measurements of target 15 at home): mean and largest
  /// figure over `procedures` repetitions of the whole procedure.
  double single_point_um = 0, single_point_max_um = 0;
  double pos_rms_um = 0, ori_rms_deg = 0;              ///< all targets visible
  double pos_rms_hidden_um = 0, ori_rms_hidden_deg = 0;  ///< one random {aa} target hidden per pose
  double pos_pred_um = 0, ori_pred_deg = 0;  ///< RMS predicted by the pose covariances (all visible)
  int poses = 0, failures = 0;
};

/// Survey (50 frames at home), bb_T_ee (same frames), single-point procedure,
/// then `poses` random poses (±30 mm, ±5° about home) measured once each.
/// `reference_window` > 1 averages the static {ee} over that many frames
/// (PoseMeasurementModel::reference_window); the first frames warm it up.
AccuracyFigures runAccuracy(const ReferenceScene& scene, const DetectionSource& source, unsigned seed,
                            int poses = 200, int reference_window = 1, int procedures = 20);

/// The model built by the survey and bb_T_ee steps of runAccuracy.
PoseMeasurementModel surveyedModel(const ReferenceScene& scene, const DetectionSource& source, std::mt19937& rng,
                                   int frames = 50);

}  // namespace stewart::vision::test
