// stewart simulate-identification: the paper's §3 simulation with a held-out validation.
#include "common.hpp"

#include "kinematics/simulation.hpp"

#include <iostream>
#include <memory>

namespace stewart::cli {

nlohmann::json simulationJson(const SimulationReport& r) {
  const AccuracyTable& v = r.validation;
  nlohmann::json j{
      {"seed", r.options.seed},
      {"poses", r.pose_set.poses.size()},
      {"rejected_nodes", r.pose_set.rejected.size()},
      {"error_mm", r.options.error_mm},
      {"noise_mm", r.options.noise_mm},
      {"noise_deg", rad2deg(r.options.noise_rad)},
      {"max_abs_param_error_mm", r.max_abs_param_error_mm},
      {"iterations", r.summary.iterations},
      {"converged", r.summary.converged},
      {"termination", r.summary.termination},
      {"residual_history", historyToJson(r.summary)},
      {"condition_number_dimensionless", r.condition_number_dimensionless},
      {"condition_number_dimensional", r.condition_number_dimensional},
      {"condition_number_at_solution", r.summary.condition_number},
      {"rank", r.summary.rank},
      {"r_a_mm", r.summary.r_a},
      {"true_params", paramsToJson(r.true_delta)},
      {"identified_params", paramsToJson(r.summary.delta_zeta)},
      {"parameter_order", parameterOrder()},
      {"validation",
       {{"n", v.after.n},
        {"fk_failures", r.validation_fk_failures},
        {"before_mean_mm", v.before.mean_mm},
        {"before_max_mm", v.before.max_mm},
        {"after_mean_mm", v.after.mean_mm},
        {"after_max_mm", v.after.max_mm},
        {"before_mean_deg", v.before.mean_deg},
        {"before_max_deg", v.before.max_deg},
        {"after_mean_deg", v.after.mean_deg},
        {"after_max_deg", v.after.max_deg},
        {"true_accuracy", toJson(r.true_accuracy.stats)},
        {"oracle_mean_mm", r.oracle.mean_mm},
        {"oracle_max_mm", r.oracle.max_mm},
        {"oracle_mean_deg", r.oracle.mean_deg},
        {"oracle_max_deg", r.oracle.max_deg},
        {"improvement_position_pct", v.improvement_mean_position_pct()},
        {"improvement_orientation_pct", v.improvement_mean_orientation_pct()}}}};
  if (r.summary.has_std_dev) j["std_dev_mm"] = paramsToJson(r.summary.std_dev);
  nlohmann::json per = nlohmann::json::array();
  for (std::size_t k = 0; k < r.validation_after.size(); ++k)
    per.push_back({{"before_mm", r.validation_before[k].dP},
                   {"after_mm", r.validation_after[k].dP},
                   {"oracle_mm", r.validation_oracle[k].dP},
                   {"before_deg", rad2deg(r.validation_before[k].dPhi)},
                   {"after_deg", rad2deg(r.validation_after[k].dPhi)},
                   {"oracle_deg", rad2deg(r.validation_oracle[k].dPhi)}});
  j["validation_poses"] = per;
  nlohmann::json poses = nlohmann::json::array();
  for (const Pose& p : r.pose_set.poses) poses.push_back(toJson(p));
  j["measurement_poses"] = poses;
  return j;
}

void registerSimulate(CLI::App& app) {
  struct Opts {
    std::string platform, report;
    SimulationOptions sim;
    double noise_deg = 0;
    bool json = false, dimensional = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* c = app.add_subcommand("simulate-identification",
                                   "The paper's §3 simulation: perturb, measure, identify, validate");
  addPlatformOption(*c, o->platform);
  c->add_option("--poses", o->sim.poses, "Measurement poses (72 = the Fig. 2 grid)")->capture_default_str();
  c->add_option("--seed", o->sim.seed, "Random seed")->capture_default_str();
  c->add_option("--error-mm", o->sim.error_mm, "delta_zeta drawn uniformly in +/-E mm")->capture_default_str();
  c->add_option("--noise-mm", o->sim.noise_mm, "Gaussian position noise sigma (mm, per axis)")->capture_default_str();
  c->add_option("--noise-deg", o->noise_deg, "Gaussian orientation noise sigma (deg, per angle)")
      ->capture_default_str();
  c->add_option("--validation", o->sim.validation, "Held-out random workspace poses")->capture_default_str();
  c->add_option("--max-iterations", o->sim.identification.max_iterations, "Identification iteration limit")
      ->capture_default_str();
  c->add_flag("--dimensional", o->dimensional, "Identify in plain mm / rad instead of the dimensionless model");
  c->add_option("--report", o->report, "Also write the JSON report to this file");
  c->add_flag("--json", o->json, "Print the JSON report instead of the text");
  c->callback([o] {
    const Geometry g = loadPlatform(o->platform);
    if (o->sim.poses < 7) throw Exit{exit_code::kBadInput, "--poses must be >= 7 (42 unknowns, 6 equations per pose)"};
    if (o->sim.error_mm < 0 || o->sim.noise_mm < 0 || o->noise_deg < 0 || o->sim.validation < 0)
      throw Exit{exit_code::kBadInput, "--error-mm, --noise-mm, --noise-deg and --validation must be >= 0"};
    o->sim.noise_rad = deg2rad(o->noise_deg);
    o->sim.identification.dimensionless = !o->dimensional;
    const SimulationReport r = simulateIdentification(g, o->sim);
    if (!r.failure.empty()) throw Exit{exit_code::kFailed, r.failure};
    const nlohmann::json j = simulationJson(r);
    if (!o->report.empty()) writeOutput(o->report, j.dump(2) + "\n");
    if (o->json) std::cout << j.dump(2) << "\n";
    else std::cout << r.text();
    if (!r.summary.converged) throw Exit{exit_code::kFailed, "identification did not converge: " + r.summary.termination};
  });
}

}  // namespace stewart::cli
