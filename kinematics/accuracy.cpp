#include "kinematics/accuracy.hpp"

#include <cmath>
#include <iomanip>
#include <sstream>

namespace stewart {

PoseError poseError(const Pose& a, const Pose& b) {
  const Vec6 d = poseDifference(a, b);
  return {d.head<3>().norm(), d.tail<3>().norm()};
}

ErrorStats errorStats(const std::vector<PoseError>& e) {
  ErrorStats s;
  s.n = static_cast<int>(e.size());
  if (e.empty()) return s;
  double ssp = 0, sso = 0;
  for (const auto& x : e) {
    s.mean_mm += x.dP;
    s.mean_deg += rad2deg(x.dPhi);
    s.max_mm = std::max(s.max_mm, x.dP);
    s.max_deg = std::max(s.max_deg, rad2deg(x.dPhi));
    ssp += x.dP * x.dP;
    sso += rad2deg(x.dPhi) * rad2deg(x.dPhi);
  }
  s.mean_mm /= s.n;
  s.mean_deg /= s.n;
  s.rms_mm = std::sqrt(ssp / s.n);
  s.rms_deg = std::sqrt(sso / s.n);
  return s;
}

namespace {
double pct(double before, double after) { return before > 0 ? (before - after) / before * 100.0 : 0.0; }
}  // namespace

double AccuracyTable::improvement_mean_position_pct() const { return pct(before.mean_mm, after.mean_mm); }
double AccuracyTable::improvement_max_position_pct() const { return pct(before.max_mm, after.max_mm); }
double AccuracyTable::improvement_mean_orientation_pct() const { return pct(before.mean_deg, after.mean_deg); }
double AccuracyTable::improvement_max_orientation_pct() const { return pct(before.max_deg, after.max_deg); }

std::string formatTable4(const AccuracyTable& t) {
  std::ostringstream os;
  os << std::fixed;
  os << "Table 4 — pose errors before and after calibration (" << t.after.n << " poses)\n";
  os << "                      before        after   improvement\n";
  auto row = [&](const char* label, double before, double after, double pct) {
    os << "  " << label << std::setprecision(4) << std::setw(10) << before << "   " << std::setw(10) << after << "   "
       << std::setprecision(3) << std::setw(8) << pct << " %\n";
  };
  row("max  dP  (mm)  ", t.before.max_mm, t.after.max_mm, t.improvement_max_position_pct());
  row("mean dP  (mm)  ", t.before.mean_mm, t.after.mean_mm, t.improvement_mean_position_pct());
  row("max  dPhi (deg)", t.before.max_deg, t.after.max_deg, t.improvement_max_orientation_pct());
  row("mean dPhi (deg)", t.before.mean_deg, t.after.mean_deg, t.improvement_mean_orientation_pct());
  return os.str();
}

Repeatability repeatability(const std::vector<Pose>& m) {
  Repeatability r;
  r.n = static_cast<int>(m.size());
  if (m.empty()) return r;
  // Mean position; mean angles as offsets from the first (no wrap problems).
  Vec6 acc = Vec6::Zero();
  for (const Pose& p : m) acc += poseDifference(p, m.front());
  acc /= r.n;
  r.mean.t = m.front().t + acc.head<3>();
  for (int k = 0; k < 3; ++k) r.mean.angles[k] = wrapAngle(m.front().angles[k] + acc[3 + k]);
  for (const Pose& p : m) {
    const PoseError e = poseError(p, r.mean);
    r.max_dP_mm = std::max(r.max_dP_mm, e.dP);
    r.max_dPhi_rad = std::max(r.max_dPhi_rad, e.dPhi);
  }
  return r;
}

}  // namespace stewart
