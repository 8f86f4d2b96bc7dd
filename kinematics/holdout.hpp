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
/// calibration's robust scale and χ² threshold (summary.robust_scale,
/// rejection_chi2); no rejection when summary.robust is None.
HoldOutValidation validateHoldOut(const Geometry& nominal, const IdentificationSummary& summary,
                                  const std::vector<Sample>& held_out, const IdentificationOptions& opt);

}  // namespace stewart
