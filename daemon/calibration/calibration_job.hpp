// What stewart-calibd does when the schedule completes ([D2]): identify the
// 42 parameters from the captured calibration samples (weighted by their
// measured covariances), judge the result on held-out samples the way the
// paper's Table 4 does, and gate it: the parameters are accepted only when
// the identification converged and the held-out error got better.
// Pure computation (runs on a background thread of the daemon).
#pragma once

#include "daemon/schedule/schedule_runner.hpp"
#include "kinematics/accuracy.hpp"
#include "kinematics/identification.hpp"

#include <string>
#include <vector>

namespace stewart::daemon {

struct CalibrationOptions {
  IdentificationOptions identification;
  /// When the schedule has no validation poses: hold out every k-th
  /// calibration sample (0 = no hold-out; then the gate uses the residuals).
  int holdout_every = 0;
  /// Held-out poses the schedule asks for (its validation count; 0 = none) and how
  /// many of them must have been captured before a result may be accepted:
  /// `min_validation` poses, or when < 0 `min_validation_fraction` of the expected
  /// ones, rounded up (at least 1 when the schedule has any).
  int expected_validation = 0;
  int min_validation = -1;
  double min_validation_fraction = 0.8;
  /// The minimum that applies: 0 when the schedule has no validation poses.
  int requiredValidation() const;
  CalibrationOptions() { identification.weight_by_covariance = true; }
};

struct CalibrationResult {
  bool accepted = false;      ///< converged and held-out error improved
  std::string reason;         ///< why not accepted, or a one-line summary
  IdentificationSummary summary;
  AccuracyTable validation;   ///< Table 4 on the held-out samples
  int n_calibration = 0, n_validation = 0, validation_fk_failures = 0;
  std::vector<PoseError> before, after;  ///< per held-out sample
  std::vector<int> calibration_indices;  ///< schedule pose index of each calibration sample (rows of the report)
  /// Held-out samples that are gross outliers against the identified model (kinematics/holdout.hpp):
  /// listed with the reason, never dropped silently (they stay in Table 4).
  std::vector<std::pair<int, std::string>> validation_outliers;

  /// report.json as the issue specifies (before/after mean/max in mm and deg,
  /// improvement %, identified_params, iterations, condition_number, n_poses, …).
  /// `extra_json`: an object whose keys are added (timings, frames dropped, …).
  std::string reportJson(const std::string& calibration_id, const std::string& extra_json = "{}") const;
};

CalibrationResult runCalibration(const Geometry& nominal, const std::vector<CapturedSample>& samples,
                                 const CalibrationOptions& opt = {});

/// CSV of every sample (index, set, legs, measured pose, σ), for the session directory.
std::string samplesCsv(const std::vector<CapturedSample>& samples);

}  // namespace stewart::daemon
