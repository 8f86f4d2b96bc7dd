// The paper's §3 simulation, Steps 1–5, plus a held-out validation:
//   1. nominal measurement pose set X (Fig. 2);
//   2. true geometry ζ + δζ (δζ uniform in ±E); the controller drives the
//      nominal IK legs q_j = IK_ζ(X_j) (Eq. 1); the platform really sits at
//      FK_{ζ+δζ}(q_j), measured with optional Gaussian noise;
//   3–5. identification (identification.hpp);
//   then M random workspace poses, measured with the same noise, judge the
//   result: before = nominal model, after = identified model, oracle = true
//   model (the noise floor).
#pragma once

#include "kinematics/accuracy.hpp"
#include "kinematics/identification.hpp"
#include "kinematics/pose_set.hpp"
#include "kinematics/true_accuracy.hpp"

#include <cstdint>

namespace stewart {

struct SimulationOptions {
  int poses = 72;
  std::uint64_t seed = 1;
  double error_mm = 1.0;          ///< δζ drawn uniformly in ±error_mm
  double noise_mm = 0.0;          ///< σ of the measured position, per axis
  double noise_rad = 0.0;         ///< σ of the measured angles, per angle
  int validation = 50;            ///< held-out random workspace poses
  PoseSetSpec spec;
  IdentificationOptions identification;
};

struct SimulationReport {
  SimulationOptions options;
  Geometry nominal, truth;
  Vec42 true_delta = Vec42::Zero();
  PoseSet pose_set;
  IdentificationSummary summary;
  double max_abs_param_error_mm = 0;       ///< max |δζ_identified − δζ_true|
  double condition_number_dimensionless = 0;  ///< cond of Eq. 13 at the nominal pose set
  double condition_number_dimensional = 0;    ///< same problem in mm / rad
  AccuracyTable validation;                ///< before / after on the held-out poses
  ErrorStats oracle;                       ///< the true geometry on the same poses
  /// Per validation pose: errors of the nominal, identified and true model (Fig. 5).
  std::vector<PoseError> validation_before, validation_after, validation_oracle;
  int validation_fk_failures = 0;
  /// True accuracy after compensation (true_accuracy.hpp) over accuracyGrid(nominal, spec).
  TrueAccuracy true_accuracy;
  std::string failure;                     ///< non-empty when the simulation could not run

  std::string text() const;
};

SimulationReport simulateIdentification(const Geometry& nominal, const SimulationOptions& opt);

}  // namespace stewart
