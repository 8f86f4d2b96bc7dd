// Held-out validation of an identification: Table 4 (nominal vs identified
// model against the measurements of samples not used in the fit), with the
// held-out set's own gross outliers listed rather than silently used or
// dropped, and the publication gate "never worse than the nominal".
#pragma once

#include "kinematics/accuracy.hpp"
#include "kinematics/identification.hpp"

#include <string>
#include <vector>

namespace stewart {

struct HoldOutValidation {
  AccuracyTable table;          ///< before = nominal, after = identified, on the accepted held-out samples
  int fk_failures = 0;          ///< samples whose FK failed with either model (left out)
  std::vector<int> rejected;    ///< indices into the held-out samples judged gross outliers
  std::vector<std::string> reasons;  ///< one per rejected
  /// The gate: the identified model's mean dP is not worse than the nominal's.
  bool identified_not_worse = true;
};

/// Each held-out sample's residual with the identified model, whitened like
/// the calibration samples (opt's σ or its covariance), is tested against the
/// χ² threshold of the calibration (summary.rejection_chi2) in units of the
/// larger of the calibration's robust scale and the held-out set's own median
/// scale; no rejection when summary.robust is None. A held-out set with no
/// sample left to compare fails the gate.
HoldOutValidation validateHoldOut(const Geometry& nominal, const IdentificationSummary& summary,
                                  const std::vector<Sample>& held_out, const IdentificationOptions& opt);

}  // namespace stewart
