#include "daemon/calibration/calibration_job.hpp"

#include "common/kinematics_json.hpp"
#include "kinematics/forward_kinematics.hpp"
#include "kinematics/holdout.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <iomanip>
#include <sstream>

namespace stewart::daemon {

namespace {

Sample toSample(const CapturedSample& c) {
  Sample s;
  s.q = c.q;
  s.measured = c.pose.mean;
  s.covariance = c.pose.covariance;
  s.has_covariance = c.pose.covariance.allFinite() && c.pose.covariance.trace() > 0;
  return s;
}

}  // namespace

int CalibrationOptions::requiredValidation() const {
  if (expected_validation <= 0) return 0;
  if (min_validation >= 0) return min_validation;
  return std::max(1, static_cast<int>(std::ceil(min_validation_fraction * expected_validation - 1e-9)));
}

namespace {

/// The held-out validation of an identified geometry: FK of the nominal and the identified geometry at the
/// held-out leg readings against the measured poses (Eq. 20); without held-out poses the calibration residuals
/// stand in (weaker; the verdict says so).
void validate(const Geometry& nominal, const std::vector<Sample>& val, const std::vector<int>& val_indices,
              const CalibrationOptions& opt, CalibrationResult& r) {
  if (val.empty()) {
    const auto& h = r.summary.history;
    r.validation.before.mean_mm = h.front().mean_position_mm;
    r.validation.before.max_mm = h.front().max_position_mm;
    r.validation.before.mean_deg = h.front().mean_orientation_deg;
    r.validation.before.max_deg = h.front().max_orientation_deg;
    r.validation.after.mean_mm = h.back().mean_position_mm;
    r.validation.after.max_mm = h.back().max_position_mm;
    r.validation.after.mean_deg = h.back().mean_orientation_deg;
    r.validation.after.max_deg = h.back().max_orientation_deg;
    r.validation.before.n = r.validation.after.n = r.n_calibration;
    return;
  }
  FkWorkspace ws;
  for (const Sample& s : val) {
    const FkResult a = forwardKinematics(nominal, s.q, s.measured, ws);
    const FkResult b = forwardKinematics(r.summary.identified, s.q, s.measured, ws);
    if (!a.ok() || !b.ok()) {
      ++r.validation_fk_failures;
      continue;
    }
    r.before.push_back(poseError(s.measured, a.pose));
    r.after.push_back(poseError(s.measured, b.pose));
  }
  r.validation.before = errorStats(r.before);
  r.validation.after = errorStats(r.after);
  // The held-out set's own gross outliers (a mis-associated target on a validation pose), listed.
  const HoldOutValidation h = validateHoldOut(nominal, r.summary, val, opt.identification);
  for (std::size_t i = 0; i < h.rejected.size(); ++i)
    r.validation_outliers.emplace_back(val_indices[static_cast<std::size_t>(h.rejected[i])], h.reasons[i]);
}

/// The gate: accepted only with the held-out poses the configuration asks for and a held-out error that improved.
void judge(bool no_held_out, const CalibrationOptions& opt, CalibrationResult& r) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(4) << "mean position error " << r.validation.before.mean_mm << " -> "
     << r.validation.after.mean_mm << " mm, orientation " << r.validation.before.mean_deg << " -> "
     << r.validation.after.mean_deg << " deg on "
     << (no_held_out ? "the calibration poses (no held-out poses)" : std::to_string(r.validation.after.n) + " held-out poses");
  const int required = opt.requiredValidation();
  const int held_out = no_held_out ? 0 : r.validation.after.n;  // evaluated held-out poses
  if (held_out < required) {
    // Never accepted without the held-out poses the configuration asks for (a resumed session
    // whose remaining poses were all skipped had published on 0 of 30).
    r.reason = std::to_string(held_out) + " of the schedule's " + std::to_string(opt.expected_validation) +
               " held-out poses were measured, " + std::to_string(required) +
               " are required (calibration.min_validation_poses): parameters not published — see the skipped poses' "
               "reasons, then measure the missing poses (--resume) or lower the minimum";
  } else if (r.validation.after.n == 0) {
    r.reason = "no held-out pose could be evaluated (forward kinematics failed on all of them)";
  } else if (!(r.validation.after.mean_mm < r.validation.before.mean_mm)) {
    r.reason = "held-out error did not improve (" + os.str() + "); parameters not published";
  } else {
    r.accepted = true;
    r.reason = os.str();
  }
}

/// What the verdict adds: an inadequate model (K2's model check; published all the same when it beats the gate)
/// and the outliers of both sets.
void addRemarks(CalibrationResult& r) {
  const ModelCheck& mc = r.summary.model_check;
  if (mc.available && !mc.adequate) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "; model check: residuals %.2fx the noise (chi2/dof, p = %.2g)", mc.chi2_per_dof,
                  mc.p_value);
    r.reason += buf;
    r.reason += mc.largest_systematic.empty() ? " — no known extension explains it"
                                              : " — largest systematic: " + mc.largest_systematic +
                                                    (mc.largest_systematic == "leg scale" ? " (try calibration.model: paper+scale)" : "");
  }
  if (!r.summary.rejected.empty())
    r.reason += "; " + std::to_string(r.summary.rejected.size()) + " calibration sample(s) rejected as outliers (report)";
  if (!r.validation_outliers.empty())
    r.reason += "; " + std::to_string(r.validation_outliers.size()) + " held-out sample(s) are outliers (listed in the report)";
}

}  // namespace

CalibrationResult runCalibration(const Geometry& nominal, const std::vector<CapturedSample>& captured,
                                 const CalibrationOptions& opt) {
  CalibrationResult r;
  std::vector<Sample> cal, val;
  bool schedule_has_validation = false;
  for (const auto& c : captured) schedule_has_validation = schedule_has_validation || c.validation;
  int k = 0;
  std::vector<int> val_indices;
  for (const auto& c : captured) {
    const bool held_out = schedule_has_validation ? c.validation
                                                  : (opt.holdout_every > 0 && (k++ % opt.holdout_every) == opt.holdout_every - 1);
    (held_out ? val : cal).push_back(toSample(c));
    (held_out ? val_indices : r.calibration_indices).push_back(c.index);
  }
  r.n_calibration = static_cast<int>(cal.size());
  r.n_validation = static_cast<int>(val.size());
  r.summary = identify(nominal, cal, opt.identification);
  if (!r.summary.converged) {
    r.reason = "identification did not converge: " + r.summary.termination;
    return r;
  }
  validate(nominal, val, val_indices, opt, r);
  judge(val.empty(), opt, r);
  addRemarks(r);
  return r;
}

std::string CalibrationResult::reportJson(const std::string& calibration_id, const std::string& extra_json) const {
  // The identification's own keys as `stewart identify` writes them (rows: the schedule's pose indices),
  // then the session's.
  nlohmann::json j = json::toJson(summary, &calibration_indices, "calibration");
  const AccuracyTable& v = validation;
  const nlohmann::json session{{"calibration_id", calibration_id},
                               {"accepted", accepted},
                               {"reason", reason},
                               {"before_mean_mm", v.before.mean_mm},
                               {"before_max_mm", v.before.max_mm},
                               {"after_mean_mm", v.after.mean_mm},
                               {"after_max_mm", v.after.max_mm},
                               {"before_mean_deg", v.before.mean_deg},
                               {"before_max_deg", v.before.max_deg},
                               {"after_mean_deg", v.after.mean_deg},
                               {"after_max_deg", v.after.max_deg},
                               {"improvement_position_pct", v.improvement_mean_position_pct()},
                               {"improvement_orientation_pct", v.improvement_mean_orientation_pct()},
                               {"improvement_max_position_pct", v.improvement_max_position_pct()},
                               {"improvement_max_orientation_pct", v.improvement_max_orientation_pct()},
                               {"n_poses", n_calibration},
                               {"n_validation", n_validation},
                               {"validation_fk_failures", validation_fk_failures}};
  for (const auto& [k, val] : session.items()) j[k] = val;
  nlohmann::json outliers = nlohmann::json::array();
  for (const auto& [index, why] : validation_outliers) outliers.push_back({{"index", index}, {"reason", why}});
  j["validation_outliers"] = outliers;
  const auto extra = nlohmann::json::parse(extra_json, nullptr, false);
  if (extra.is_object())
    for (const auto& [k, val] : extra.items()) j[k] = val;
  return j.dump(2) + "\n";
}

std::string samplesCsv(const std::vector<CapturedSample>& samples) {
  std::ostringstream os;
  os << std::setprecision(12);
  os << "index,set,utime,q1_mm,q2_mm,q3_mm,q4_mm,q5_mm,q6_mm,x_mm,y_mm,z_mm,alpha_deg,beta_deg,gamma_deg,"
        "sigma_x_mm,sigma_y_mm,sigma_z_mm,sigma_alpha_deg,sigma_beta_deg,sigma_gamma_deg,frames_used,frames_rejected\n";
  for (const auto& s : samples) {
    os << s.index << "," << (s.validation ? "validation" : "calibration") << "," << s.utime;
    for (int i = 0; i < kLegs; ++i) os << "," << s.q[i];
    for (int c = 0; c < 3; ++c) os << "," << s.pose.mean.t[c];
    for (int c = 0; c < 3; ++c) os << "," << rad2deg(s.pose.mean.angles[c]);
    for (int c = 0; c < 6; ++c) {
      const double sd = std::sqrt(std::max(0.0, s.pose.covariance(c, c)));
      os << "," << (c < 3 ? sd : rad2deg(sd));
    }
    os << "," << s.pose.used << "," << s.pose.rejected << "\n";
  }
  return os.str();
}

}  // namespace stewart::daemon
