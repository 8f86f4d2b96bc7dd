// stewart identify: dataset (q + measured pose rows) + nominal geometry → identified geometry + report.
#include "common.hpp"

#include "kinematics/config_error.hpp"
#include "kinematics/dataset.hpp"
#include "kinematics/geometry_yaml.hpp"

#include <cstdio>
#include <iostream>
#include <memory>

namespace stewart::cli {

namespace {

/// Table 4 on held-out samples: nominal vs identified model against the measurement
/// (a sample whose FK fails with either model counts once in `failures`).
AccuracyTable validate(const Geometry& nominal, const Geometry& identified, const std::vector<Sample>& v,
                       int& failures) {
  int fa = 0, fb = 0;
  const std::vector<PoseError> before = sampleErrors(nominal, v, fa);
  const std::vector<PoseError> after = sampleErrors(identified, v, fb);
  failures = std::max(fa, fb);
  return {errorStats(before), errorStats(after)};
}

}  // namespace

void registerIdentify(CLI::App& app) {
  struct Opts {
    std::string platform, data, out, report, text;
    double sigma_mm = 0, sigma_deg = 0;
    bool weighted = false, dimensional = false, json = false;
    int max_iterations = 10;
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
  c->add_flag("--weighted", o->weighted, "Weight poses by their covariance (sigma columns or --sigma-*)");
  c->add_flag("--dimensional", o->dimensional, "Solve in plain mm / rad instead of the dimensionless model");
  c->add_option("--max-iterations", o->max_iterations, "Iteration limit (paper: 10)")->capture_default_str();
  c->add_flag("--json", o->json, "Print the JSON report to stdout instead of the text report");
  c->callback([o] {
    const Geometry nominal = loadPlatform(o->platform);
    Dataset d;
    try {
      d = loadDataset(o->data);
    } catch (const ConfigError& e) {
      throw Exit{2, e.what()};
    }
    if (o->sigma_mm < 0 || o->sigma_deg < 0) throw Exit{2, "--sigma-mm and --sigma-deg must be >= 0"};
    IdentificationOptions opt;
    opt.max_iterations = o->max_iterations;
    opt.dimensionless = !o->dimensional;
    opt.weight_by_covariance = o->weighted;
    opt.sigma_position_mm = o->sigma_mm;
    opt.sigma_orientation_rad = deg2rad(o->sigma_deg);
    const IdentificationSummary s = identify(nominal, d.calibration, opt);
    nlohmann::json j = toJson(s);
    j["dataset"] = o->data;
    j["platform"] = o->platform;
    if (!d.validation.empty()) {
      int failures = 0;
      const AccuracyTable t = validate(nominal, s.identified, d.validation, failures);
      j["validation"] = {{"before", toJson(t.before)},
                         {"after", toJson(t.after)},
                         {"fk_failures", failures},
                         {"improvement_position_pct", t.improvement_mean_position_pct()},
                         {"improvement_orientation_pct", t.improvement_mean_orientation_pct()}};
      if (!o->json) std::cout << formatTable4(t);
    }
    std::string text = s.FullReport();
    if (!o->report.empty()) writeOutput(o->report, j.dump(2) + "\n");
    if (!o->text.empty()) writeOutput(o->text, text);
    if (o->json) std::cout << j.dump(2) << "\n";
    else std::cout << text;
    if (!s.converged) throw Exit{1, "identification did not converge (" + s.termination + "); " + o->out + " not written"};
    Geometry out = s.identified;
    out.name = nominal.name + "-identified";
    const std::string err = saveGeometry(o->out, out,
                                         {{"source", "identified"},
                                          {"nominal", o->platform},
                                          {"dataset", o->data},
                                          {"poses", std::to_string(s.n_poses)},
                                          {"iterations", std::to_string(s.iterations)}});
    if (!err.empty()) throw Exit{1, err};
    if (!o->json) std::printf("wrote %s\n", o->out.c_str());
  });
}

}  // namespace stewart::cli
