#include "kinematics/holdout.hpp"

#include <cmath>
#include <iomanip>
#include <sstream>

namespace stewart {

HoldOutValidation validateHoldOut(const Geometry& nominal, const IdentificationSummary& summary,
                                  const std::vector<Sample>& held_out, const IdentificationOptions& opt) {
  HoldOutValidation v;
  const double scale = summary.dimensionless ? summary.r_a : 1.0;
  Vec6 D;
  D << Vec3::Constant(1 / scale), Vec3::Constant(1.0);
  FkWorkspace ws;
  std::vector<PoseError> before, after;
  for (std::size_t j = 0; j < held_out.size(); ++j) {
    const Sample& s = held_out[j];
    const FkResult a = forwardKinematics(nominal, s.q, s.measured, ws);
    const FkResult b = forwardKinematics(summary.identified, s.q, s.measured, ws);
    if (!a.ok() || !b.ok()) {
      ++v.fk_failures;
      continue;
    }
    if (summary.robust != RobustLoss::None && summary.robust_scale > 0 && summary.rejection_chi2 > 0) {
      const Vec6 dXr = D.asDiagonal() * poseDifference(s.measured, b.pose);
      const double chi2 = std::pow((sampleWhitening(s, opt, scale) * dXr).norm() / summary.robust_scale, 2);
      if (chi2 > summary.rejection_chi2) {
        std::ostringstream why;
        why << std::setprecision(3) << "outlier: chi2 " << chi2 << " > " << summary.rejection_chi2
            << " against the identified model (calibration robust scale)";
        v.rejected.push_back(static_cast<int>(j));
        v.reasons.push_back(why.str());
        continue;
      }
    }
    before.push_back(poseError(s.measured, a.pose));
    after.push_back(poseError(s.measured, b.pose));
  }
  v.table = {errorStats(before), errorStats(after)};
  v.identified_not_worse = v.table.after.mean_mm <= v.table.before.mean_mm;
  return v;
}

}  // namespace stewart
