// A seeded synthetic rig for the "real rig" cases of issue K2: the true
// geometry is the nominal plus uniform errors on all 42 parameters (optionally
// with actuator scale errors k_i outside them); the controller drives the
// nominal IK legs q_j = IK_nominal(X_j); the platform reaches FK_true(q_j),
// measured with Gaussian noise; some samples can be grossly wrong (a
// mis-associated target: the measured position displaced by outlier_mm in a
// random direction).
#pragma once

#include "kinematics/identification.hpp"
#include "kinematics/pose_set.hpp"
#include "kinematics/true_accuracy.hpp"

#include <cstdint>
#include <vector>

namespace stewart {

struct SyntheticRigOptions {
  int poses = 72;                 ///< Fig. 2 grid for 72, Halton otherwise
  std::vector<Pose> commanded;    ///< use these poses instead (e.g. an optimised set)
  std::uint64_t seed = 1;
  double error_mm = 1.5;          ///< δζ uniform in ±error_mm on all 42 parameters
  double scale_error = 0;         ///< k_i = ±scale_error (random signs), e.g. 0.002
  double noise_mm = 0.015;        ///< σ per position axis
  double noise_rad = 0.005 * M_PI / 180.0;  ///< σ per angle
  int outliers = 0;               ///< samples displaced by outlier_mm
  double outlier_mm = 1.7;
  int validation = 0;             ///< random held-out workspace poses, same noise
  PoseSetSpec spec;
};

struct SyntheticRig {
  Geometry truth;
  Vec42 true_delta = Vec42::Zero();
  std::vector<Pose> commanded;
  std::vector<Sample> calibration, validation;
  std::vector<int> outlier_indices;  ///< into calibration, ascending
  std::string failure;               ///< non-empty when a true FK failed
};

SyntheticRig makeSyntheticRig(const Geometry& nominal, const SyntheticRigOptions& opt);

/// Identification options that know the rig's measurement noise (σ of
/// SyntheticRigOptions' defaults: 15 µm, 0.005°), with the given estimator and model.
IdentificationOptions knownNoiseOptions(RobustLoss robust, const std::string& model = "paper",
                                        const SyntheticRigOptions& rig = {});

/// One synthetic calibration judged by its true accuracy: generate the rig,
/// identify, then command every pose of `grid` through the identified geometry.
struct SyntheticCalibration {
  SyntheticRig rig;
  IdentificationSummary summary;
  TrueAccuracy accuracy;
};
SyntheticCalibration calibrateSynthetic(const Geometry& nominal, const SyntheticRigOptions& rig_opt,
                                        const IdentificationOptions& id_opt, const std::vector<Pose>& grid);

}  // namespace stewart
