#include "kinematics/holdout.hpp"

#include <algorithm>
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
  struct Row {
    std::size_t j;
    PoseError before, after;
    double d;  // |W·δX_r| against the identified model
  };
  std::vector<Row> rows;
  std::vector<double> dv;
  for (std::size_t j = 0; j < held_out.size(); ++j) {
    const Sample& s = held_out[j];
    const FkResult a = forwardKinematics(nominal, s.q, s.measured, ws);
    const FkResult b = forwardKinematics(summary.identified, s.q, s.measured, ws);
    if (!a.ok() || !b.ok()) {
      ++v.fk_failures;
      continue;
    }
    const Vec6 dXr = D.asDiagonal() * poseDifference(s.measured, b.pose);
    rows.push_back({j, poseError(s.measured, a.pose), poseError(s.measured, b.pose),
                    (sampleWhitening(s, opt, scale) * dXr).norm()});
    dv.push_back(rows.back().d);
  }
  // The scale: the calibration's robust scale, or the held-out set's own median
  // residual if larger — a held-out set that disagrees with the model as a whole
  // is a worse model, not a set of outliers.
  std::sort(dv.begin(), dv.end());
  const double s_val = dv.empty() ? 0.0 : std::max(summary.robust_scale, dv[dv.size() / 2] / 2.31256);
  const bool test = summary.robust != RobustLoss::None && s_val > 0 && summary.rejection_chi2 > 0;
  std::vector<PoseError> before, after;
  for (const Row& r : rows) {
    const double chi2 = test ? std::pow(r.d / s_val, 2) : 0.0;
    if (chi2 > summary.rejection_chi2) {
      std::ostringstream why;
      why << std::setprecision(3) << "outlier: chi2 " << chi2 << " > " << summary.rejection_chi2
          << " against the identified model";
      v.rejected.push_back(static_cast<int>(r.j));
      v.reasons.push_back(why.str());
      continue;
    }
    before.push_back(r.before);
    after.push_back(r.after);
  }
  v.table = {errorStats(before), errorStats(after)};
  // No held-out sample left to judge by (all failed or rejected) is not a pass.
  v.identified_not_worse = held_out.empty() || (!after.empty() && v.table.after.mean_mm <= v.table.before.mean_mm);
  return v;
}

}  // namespace stewart
