// stewart evaluate: per-sample pose errors of one or more geometries on a dataset —
// FK of each sample's leg readings (Eq. 1) against its measured pose, dP and dΦ as
// in Table 4 / Fig. 5. The demo uses it for the before/after errors per validation
// pose and for the oracle (the true geometry of the simulated rig).
#include "common.hpp"

#include "kinematics/config_error.hpp"
#include "kinematics/dataset.hpp"

#include <cstdio>
#include <iostream>
#include <memory>

namespace stewart::cli {

void registerEvaluate(CLI::App& app) {
  struct Opts {
    std::string data, out;
    std::vector<std::string> geometries;
    bool all = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* c = app.add_subcommand(
      "evaluate", "Pose errors per sample of geometries on a dataset (FK of the legs vs the measured pose; Table 4, Fig. 5)");
  c->add_option("--data", o->data, "dataset CSV (stewart identify's format; the daemon's samples.csv)")->required();
  c->add_option("--geometry", o->geometries, "geometry YAML files to evaluate (repeat the option)")->required();
  c->add_flag("--all", o->all, "every sample, not only the validation ones");
  c->add_option("--out", o->out, "JSON file (default: stdout)");
  c->callback([o] {
    Dataset d;
    try {
      d = loadDataset(o->data);
    } catch (const ConfigError& e) {
      throw Exit{2, e.what()};
    }
    std::vector<Sample> samples = d.validation;
    if (o->all || samples.empty()) samples.insert(samples.end(), d.calibration.begin(), d.calibration.end());
    if (samples.empty()) throw Exit{2, o->data + ": no samples"};
    nlohmann::json out;
    out["data"] = o->data;
    out["samples"] = samples.size();
    out["set"] = o->all || d.validation.empty() ? "all" : "validation";
    nlohmann::json results = nlohmann::json::array();
    for (const std::string& path : o->geometries) {
      const Geometry g = loadPlatform(path);
      int failures = 0;
      const std::vector<PoseError> e = sampleErrors(g, samples, failures);
      nlohmann::json dp = nlohmann::json::array(), dphi = nlohmann::json::array();
      for (const PoseError& x : e) {
        dp.push_back(x.dP);
        dphi.push_back(rad2deg(x.dPhi));
      }
      results.push_back({{"geometry", path}, {"name", g.name}, {"fk_failures", failures}, {"stats", toJson(errorStats(e))},
                         {"dP_mm", dp}, {"dPhi_deg", dphi}});
    }
    out["results"] = results;
    if (o->out.empty()) std::cout << out.dump(2) << "\n";
    else writeOutput(o->out, out.dump(2) + "\n");
  });
}

}  // namespace stewart::cli
