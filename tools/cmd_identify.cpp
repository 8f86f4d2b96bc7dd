// stewart identify: dataset (q + measured pose rows) + nominal geometry → identified geometry + report.
#include "common.hpp"

#include "common/config_error.hpp"
#include "kinematics/dataset.hpp"
#include "kinematics/geometry_yaml.hpp"
#include "kinematics/holdout.hpp"

#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>

namespace stewart::cli {

void registerIdentify(CLI::App& app) {
  struct Opts {
    std::string platform, data, out, report, text;
    double sigma_mm = 0, sigma_deg = 0;
    bool weighted = false, dimensional = false, json = false;
    int max_iterations = 10;
    std::string robust = "huber", model = "paper";
    double prior_mm = 0;
    std::size_t max_rows = DatasetLimits::kDefaultMaxRows;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* c = app.add_subcommand(
      "identify", "Identify the 42 parameter errors from a dataset (dimensionless error model, §2-3)");
  addPlatformOption(*c, o->platform)->description("Nominal platform geometry YAML (default: the reference)");
  c->add_option("--data", o->data,
                "CSV: q1_mm..q6_mm,x_mm,y_mm,z_mm,alpha_deg,beta_deg,gamma_deg[,set] (see kinematics/dataset.hpp)")
      ->required();
  c->add_option("--out", o->out, "Identified geometry YAML (written only when identification converged)")->required();
  c->add_option("--report", o->report, "JSON report file");
  c->add_option("--text", o->text, "Text report file (FullReport)");
  c->add_option("--sigma-mm", o->sigma_mm, "Position measurement sigma (mm), for parameter std. devs");
  c->add_option("--sigma-deg", o->sigma_deg, "Orientation measurement sigma (deg), for parameter std. devs");
  c->add_flag("--weighted", o->weighted,
              "Weight poses by their covariance (sigma_pos_mm/sigma_ang_deg or the daemon's sigma_x_mm.. "
              "sigma_gamma_deg columns, else --sigma-*)");
  c->add_option("--robust", o->robust,
                "Robust estimation: huber (default), cauchy, or none (plain least squares, the paper)")
      ->capture_default_str();
  c->add_option("--model", o->model, "Error model: paper (42 parameters, default) or paper+scale (+6 leg scales k_i)")
      ->capture_default_str();
  c->add_option("--prior-mm", o->prior_mm,
                "Prior sigma (mm) of every parameter about nominal, e.g. the manufacturing tolerance (needs sigmas)");
  c->add_flag("--dimensional", o->dimensional, "Solve in plain mm / rad instead of the dimensionless model");
  c->add_option("--max-iterations", o->max_iterations, "Iteration limit (paper: 10)")->capture_default_str();
  c->add_flag("--json", o->json, "Print the JSON report to stdout instead of the text report");
  c->add_option("--max-rows", o->max_rows,
                "Refuse datasets with more data rows (or a file larger than N KiB + 64 KiB) before identifying: memory "
                "grows by about 3.6 KiB per row, 5.9 KiB with sigmas (README.md, Limits on big inputs)")
      ->capture_default_str();
  c->callback([o] {
    const Geometry nominal = loadPlatform(o->platform);
    Dataset d;
    try {
      DatasetLimits limits;
      limits.max_rows = o->max_rows;
      limits.option = "--max-rows";
      d = loadDataset(o->data, limits);
    } catch (const ConfigError& e) {
      throw Exit{exit_code::kBadInput, e.what()};
    }
    if (o->sigma_mm < 0 || o->sigma_deg < 0) throw Exit{exit_code::kBadInput, "--sigma-mm and --sigma-deg must be >= 0"};
    if (!(o->prior_mm >= 0)) throw Exit{exit_code::kBadInput, "--prior-mm must be >= 0"};
    IdentificationOptions opt;
    if (!parseRobustLoss(o->robust, opt.robust))
      throw Exit{exit_code::kBadInput, "--robust '" + o->robust + "': use huber, cauchy or none"};
    ErrorModel em;
    std::string why;
    if (!makeErrorModel(o->model, em, &why)) throw Exit{exit_code::kBadInput, "--model: " + why};
    opt.model = o->model;
    opt.prior_sigma_mm = o->prior_mm;
    opt.max_iterations = o->max_iterations;
    opt.dimensionless = !o->dimensional;
    opt.weight_by_covariance = o->weighted;
    opt.sigma_position_mm = o->sigma_mm;
    opt.sigma_orientation_rad = deg2rad(o->sigma_deg);
    const IdentificationSummary s = identify(nominal, d.calibration, opt);
    // The JSON report has an object per sample (about 1 KiB each in memory): built only when asked for.
    const bool want_json = o->json || !o->report.empty();
    nlohmann::json j;
    if (want_json) {
      j = toJson(s, &d.calibration_rows);
      j["dataset"] = o->data;
      j["platform"] = o->platform;
    }
    double before_mean_mm = 0, after_mean_mm = 0;
    std::string text = s.FullReport();
    bool worse = false;
    if (!d.validation.empty()) {
      const HoldOutValidation v = validateHoldOut(nominal, s, d.validation, opt);
      const AccuracyTable& t = v.table;
      nlohmann::json vr = nlohmann::json::array();
      std::ostringstream vt;
      vt << "\nHeld-out validation: " << d.validation.size() << " samples, " << v.rejected.size()
         << " rejected as outliers (dataset rows):\n";
      for (std::size_t k = 0; k < v.rejected.size(); ++k) {
        const int row = d.validation_rows[static_cast<std::size_t>(v.rejected[k])];
        vr.push_back({{"index", row}, {"set", "validation"}, {"reason", v.reasons[k]}});
        vt << "  row " << row << ": " << v.reasons[k] << "\n";
      }
      vt << formatTable4(t);
      worse = !v.identified_not_worse;
      before_mean_mm = t.before.mean_mm;
      after_mean_mm = t.after.mean_mm;
      if (want_json)
        j["validation"] = {{"before", toJson(t.before)},
                         {"after", toJson(t.after)},
                         {"fk_failures", v.fk_failures},
                         {"rejected_samples", vr},
                         {"identified_not_worse", v.identified_not_worse},
                         {"improvement_position_pct", t.improvement_mean_position_pct()},
                         {"improvement_orientation_pct", t.improvement_mean_orientation_pct()}};
      text += vt.str();
    }
    // The per-sample table with dataset rows instead of calibration indices.
    std::ostringstream rows;
    rows << "\nRejected calibration samples (dataset rows, 0-based, header and comments not counted):";
    for (int k : s.rejected) rows << " " << d.calibration_rows[static_cast<std::size_t>(k)];
    rows << (s.rejected.empty() ? " none\n" : "\n");
    text += rows.str();
    if (!o->report.empty()) writeOutput(o->report, j.dump(2) + "\n");
    if (!o->text.empty()) writeOutput(o->text, text);
    if (o->json) std::cout << j.dump(2) << "\n";
    else std::cout << text;
    if (!s.converged) throw Exit{exit_code::kFailed, "identification did not converge (" + s.termination + "); " + o->out + " not written"};
    if (worse)
      throw Exit{exit_code::kFailed, "the identified geometry is worse than the nominal on the held-out samples (mean dP " +
                        std::to_string(after_mean_mm) + " mm against " + std::to_string(before_mean_mm) +
                        " mm): check the rejected samples and the model check; " + o->out + " not written"};
    Geometry out = s.identified;
    out.name = nominal.name + "-identified";
    const std::string err = saveGeometry(o->out, out,
                                         {{"source", "identified"},
                                          {"nominal", o->platform},
                                          {"dataset", o->data},
                                          {"poses", std::to_string(s.n_poses)},
                                          {"iterations", std::to_string(s.iterations)},
                                          {"model", s.model},
                                          {"robust", toString(s.robust)},
                                          {"rejected_samples", std::to_string(s.rejected.size())}});
    if (!err.empty()) throw Exit{exit_code::kFailed, err};
    if (!o->json) std::printf("wrote %s\n", o->out.c_str());
  });
}

}  // namespace stewart::cli
