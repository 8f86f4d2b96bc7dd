// The real platform of the simulated rig ([E1]): nominal geometry + δζ, plus
// effects outside the 42-parameter model (each off by default) so that later
// work can be judged against them.
#pragma once

#include "kinematics/accuracy.hpp"
#include "kinematics/geometry.hpp"
#include "kinematics/pose_set.hpp"

#include <cstdint>
#include <string>

namespace stewart::sim {

struct TruthEffects {
  /// True extension = actuator_scale_i · extension (a lead-screw pitch error); 1 = off.
  std::array<double, kLegs> actuator_scale{1, 1, 1, 1, 1, 1};
  /// Dead band of each actuator's drive train on reversal (mm); 0 = off.
  double backlash_mm = 0.0;
};

struct Truth {
  Geometry geometry;             ///< nominal + δζ
  Vec42 delta_zeta = Vec42::Zero();
  TruthEffects effects;
};

struct TruthOptions {
  /// Mean position error before calibration to aim for (mm; the paper's
  /// Table 4: 2.539 mm). δζ is drawn uniform in ±1 and scaled to it.
  double target_mean_position_mm = 2.5;
  /// Or a fixed range: δζ uniform in ±error_mm (used when > 0).
  double error_mm = 0.0;
  std::uint64_t seed = 1;
  PoseSetSpec workspace;  ///< box over which the before-error is evaluated
  int evaluation_poses = 200;
};

/// Draws the true geometry. The before-calibration error (nominal model vs
/// truth on random workspace poses) is reported in `before`.
Truth drawTruth(const Geometry& nominal, const TruthOptions& opt, ErrorStats* before = nullptr);

/// Before-calibration pose error of `truth` against `nominal` on n random
/// workspace poses (legs from nominal IK, pose from true FK).
ErrorStats beforeCalibrationError(const Geometry& nominal, const Geometry& truth, const PoseSetSpec& box, int n,
                                  std::uint64_t seed);

/// Truth file: a geometry YAML (loadable as a platform) + `truth:` section.
std::string truthToYaml(const Truth& t);
std::string saveTruth(const std::string& path, const Truth& t);  ///< atomic; "" or the error
Truth loadTruth(const std::string& path, const Geometry& nominal);  ///< throws ConfigError

}  // namespace stewart::sim
