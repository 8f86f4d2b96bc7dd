#include "common/kinematics_json.hpp"

namespace stewart::json {

nlohmann::json toJson(const Pose& p) {
  return {{"t_mm", {p.t[0], p.t[1], p.t[2]}},
          {"angles_deg", {rad2deg(p.angles[0]), rad2deg(p.angles[1]), rad2deg(p.angles[2])}}};
}

nlohmann::json toJson(const ErrorStats& s) {
  return {{"n", s.n},          {"mean_mm", s.mean_mm},   {"max_mm", s.max_mm}, {"rms_mm", s.rms_mm},
          {"mean_deg", s.mean_deg}, {"max_deg", s.max_deg}, {"rms_deg", s.rms_deg}};
}

nlohmann::json paramsToJson(const Vec42& z) {
  nlohmann::json j = nlohmann::json::object();
  for (int k = 0; k < kParams; ++k) j[parameterName(k)] = z[k];
  return j;
}

nlohmann::json parameterOrder() {
  nlohmann::json j = nlohmann::json::array();
  for (int k = 0; k < kParams; ++k) j.push_back(parameterName(k));
  return j;
}

nlohmann::json historyToJson(const IdentificationSummary& s) {
  nlohmann::json h = nlohmann::json::array();
  for (const auto& r : s.history)
    h.push_back({{"iteration", r.iteration},
                 {"residual_norm", r.residual_norm},
                 {"mean_position_mm", r.mean_position_mm},
                 {"max_position_mm", r.max_position_mm},
                 {"mean_orientation_deg", r.mean_orientation_deg},
                 {"max_orientation_deg", r.max_orientation_deg},
                 {"step_norm_mm", r.step_norm_mm},
                 {"poses_used", r.poses_used}});
  return h;
}

nlohmann::json toJson(const ModelCheck& m) {
  nlohmann::json j{{"available", m.available}, {"note", m.note}};
  if (!m.available) return j;
  j["chi2"] = m.chi2;
  j["dof"] = m.dof;
  j["chi2_per_dof"] = m.chi2_per_dof;
  j["p_value"] = m.p_value;
  j["adequate"] = m.adequate;
  j["largest_systematic"] = m.largest_systematic.empty() ? nlohmann::json(nullptr) : nlohmann::json(m.largest_systematic);
  if (!m.largest_systematic.empty()) j["systematic_share"] = m.systematic_share;
  return j;
}

nlohmann::json toJson(const IdentificationSummary& s, const std::vector<int>* rows, const char* set) {
  auto row = [&](int k) { return rows && k < static_cast<int>(rows->size()) ? (*rows)[static_cast<std::size_t>(k)] : k; };
  nlohmann::json j{{"converged", s.converged},
                   {"termination", s.termination},
                   {"iterations", s.iterations},
                   {"dimensionless", s.dimensionless},
                   {"r_a_mm", s.r_a},
                   {"n_poses", s.n_poses},
                   {"rank", s.rank},
                   {"condition_number", s.condition_number},
                   {"residual_history", historyToJson(s)},
                   {"identified_params", paramsToJson(s.delta_zeta)},
                   {"parameter_order", parameterOrder()},
                   {"excluded", s.excluded}};
  if (s.has_std_dev) j["std_dev_mm"] = paramsToJson(s.std_dev);
  if (s.covariance_params.size() > 0) {  // rows and columns in parameter_order, then the extension parameters
    nlohmann::json cov = nlohmann::json::array();
    for (Eigen::Index r = 0; r < s.covariance_params.rows(); ++r) {
      std::vector<double> row(static_cast<std::size_t>(s.covariance_params.cols()));
      for (Eigen::Index c = 0; c < s.covariance_params.cols(); ++c) row[static_cast<std::size_t>(c)] = s.covariance_params(r, c);
      cov.push_back(row);
    }
    j["parameter_covariance"] = cov;
    j["covariance_scale"] = s.covariance_scale;  // the measurements' covariances inflated by (Birge ratio)
  }
  std::vector<double> sv(s.singular_values.data(), s.singular_values.data() + s.singular_values.size());
  j["singular_values"] = sv;
  j["model"] = s.model;
  j["robust"] = toString(s.robust);
  j["robust_scale"] = s.robust_scale;
  if (!s.robust_note.empty()) j["robust_note"] = s.robust_note;
  j["rejection_chi2"] = s.rejection_chi2;
  j["prior_sigma_mm"] = s.prior_sigma_mm;
  if (s.delta_params.size() > kParams) {  // extension parameters (k_i, dimensionless)
    nlohmann::json ext = nlohmann::json::object(), sd = nlohmann::json::object();
    for (Eigen::Index k = kParams; k < s.delta_params.size(); ++k) {
      ext[s.parameter_names[static_cast<std::size_t>(k)]] = s.delta_params[k];
      if (s.has_std_dev) sd[s.parameter_names[static_cast<std::size_t>(k)]] = s.std_dev_params[k];
    }
    j["extension_params"] = ext;
    if (s.has_std_dev) j["extension_std_dev"] = sd;
  }
  nlohmann::json rej = nlohmann::json::array();
  for (int k : s.rejected) rej.push_back(row(k));
  j["rejected_samples"] = rej;
  nlohmann::json table = nlohmann::json::array();
  for (const auto& r : s.sample_residuals)
    table.push_back({{"index", row(r.index)}, {"set", set}, {"normalised_residual", r.normalised}, {"chi2", r.chi2},
                     {"weight", r.weight}, {"rejected", r.rejected}, {"reason", r.reason}});
  j["samples"] = table;
  j["model_check"] = toJson(s.model_check);
  const Observability& o = s.observability;
  nlohmann::json corr = nlohmann::json::array();
  for (const auto& c : o.correlations) corr.push_back({{"a", c.a}, {"b", c.b}, {"r", c.r}});
  std::vector<double> osv(o.singular_values.data(), o.singular_values.data() + o.singular_values.size());
  j["observability"] = {{"O1", o.O1}, {"singular_values", osv}, {"weakest", o.weakest}, {"correlations_above_0.95", corr}};
  return j;
}

}  // namespace stewart::json
