// The accuracy procedure of acceptance item 2, independent of where the
// detections come from (projected centres now, rendered + detected images later).
#pragma once

#include "reference_scene.hpp"

#include "vision/stereo/metrology.hpp"
#include "vision/stereo/pose_measurement.hpp"

namespace stewart::vision::test {

struct AccuracyFigures {
  double single_point_um = 0;        ///< ASME B89.4.22, 30 measurements of target 15 at home
  double pos_rms_um = 0, ori_rms_deg = 0;              ///< all targets visible
  double pos_rms_hidden_um = 0, ori_rms_hidden_deg = 0;  ///< one random {aa} target hidden per pose
  double pos_pred_um = 0, ori_pred_deg = 0;  ///< RMS predicted by the pose covariances (all visible)
  int poses = 0, failures = 0;
};

/// Survey (50 frames at home), bb_T_ee (same frames), single-point procedure,
/// then `poses` random poses (±30 mm, ±5° about home) measured once each.
AccuracyFigures runAccuracy(const ReferenceScene& scene, const DetectionSource& source, unsigned seed,
                            int poses = 200);

/// The model built by the survey and bb_T_ee steps of runAccuracy.
PoseMeasurementModel surveyedModel(const ReferenceScene& scene, const DetectionSource& source, std::mt19937& rng,
                                   int frames = 50);

}  // namespace stewart::vision::test
