// stewart evaluate: per-sample pose errors of one or more geometries on a dataset —
// FK of each sample's leg readings (Eq. 1) against its measured pose, dP and dΦ as
// in Table 4 / Fig. 5. The demo uses it for the before/after errors per validation
// pose and for the oracle (the true geometry of the simulated rig).
//
// With --truth TRUE.yaml: the true accuracy after compensation instead (issue K2):
// over a dense workspace grid, command X, legs q = IK_G(X) from each --geometry G,
// the pose FK_TRUE(q) the true platform reaches; mean / max / RMS of dP, dΦ, and
// per pose (for scripts/plot_workspace_map.py). With --covariance REPORT.json (an identification's report:
// `stewart identify --out`, the daemon's SESSION/report.json) also the noise floor the identification's
// parameter covariance predicts for that true accuracy (predictedAccuracy).
#include "common.hpp"

#include "common/config_error.hpp"
#include "kinematics/dataset.hpp"
#include "kinematics/true_accuracy.hpp"
#include "vision/stereo/pose_measurement.hpp"
#include "vision/stereo/target_layout.hpp"

#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>

namespace stewart::cli {

namespace {

/// bb_T_ee's covariance (Eq. 15; a `stewart survey` file or the daemon's SESSION/bb_T_ee.yaml) as the error of
/// the measurement's {B} that every measured pose shares: B_T_A = B_T_bb·bb_T_ee·ee_T_aa·(A_T_aa)⁻¹, so a left
/// perturbation ξ of bb_T_ee is the left perturbation Ad(B_T_bb)·ξ of every B_T_A (the layout's B_T_bb).
Mat6 frameCovariance(const std::string& bb_T_ee_path, const std::string& layout_path) {
  const vision::BbTee b = vision::loadBbTee(bb_T_ee_path);
  if (!b.ok) throw Exit{exit_code::kBadInput, bb_T_ee_path + ": " + b.reason};
  const vision::TargetLayout layout = vision::loadTargetLayout(layout_path);
  const Mat6 Ad = vision::adjoint(layout.B_T_bb);
  return Ad * b.covariance * Ad.transpose();
}

nlohmann::json predictedFloor(const std::string& path, const Geometry& g, const std::vector<Pose>& grid,
                              const Mat6* frame_covariance) {
  std::ifstream f(path);
  if (!f) throw Exit{exit_code::kBadInput, path + ": cannot be read"};
  const nlohmann::json j = nlohmann::json::parse(f, nullptr, false);
  if (!j.is_object() || !j.contains("parameter_covariance") || !j.contains("model"))
    throw Exit{exit_code::kBadInput, path + ": no parameter_covariance and model (an identification with measurement "
                                             "sigmas writes them)"};
  ErrorModel model;
  std::string why;
  if (!makeErrorModel(j["model"].get<std::string>(), model, &why)) throw Exit{exit_code::kBadInput, path + ": " + why};
  const auto& rows = j["parameter_covariance"];
  Eigen::MatrixXd C(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(rows.size()));
  for (std::size_t r = 0; r < rows.size(); ++r) {
    if (!rows[r].is_array() || rows[r].size() != rows.size())
      throw Exit{exit_code::kBadInput, path + ": parameter_covariance is not square"};
    for (std::size_t c = 0; c < rows.size(); ++c)
      C(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = rows[r][c].get<double>();
  }
  const PredictedAccuracy p = predictedAccuracy(model, g, C, grid, 200, 1, frame_covariance);
  if (!p.failure.empty()) throw Exit{exit_code::kBadInput, path + ": " + p.failure};
  std::fprintf(stderr, "predicted floor (%s%s, %d draws of its parameter covariance): mean %.4f / max %.4f / RMS %.4f mm, "
               "mean %.5f deg\n", path.c_str(), frame_covariance ? " and the frame's" : "", p.draws, p.stats.mean_mm,
               p.stats.max_mm, p.stats.rms_mm, p.stats.mean_deg);
  return {{"covariance", path},   {"model", model.name},          {"draws", p.draws},
          {"failures", p.failures}, {"mean_mm_p10", p.mean_mm_p10}, {"mean_mm_p90", p.mean_mm_p90},
          {"with_frame_covariance", frame_covariance != nullptr}, {"stats", toJson(p.stats)}};
}

}  // namespace

void registerEvaluate(CLI::App& app) {
  struct Opts {
    std::string data, out, truth, covariance, frame_covariance, layout;
    std::vector<std::string> geometries;
    bool all = false;
    int grid_min = 400;
    std::vector<double> prange{50, 50, 30}, orange{10, 10, 10};
  };
  auto o = std::make_shared<Opts>();
  CLI::App* c = app.add_subcommand(
      "evaluate", "Pose errors per sample of geometries on a dataset (FK of the legs vs the measured pose; Table 4, Fig. 5)");
  c->add_option("--data", o->data, "dataset CSV (stewart identify's format; the daemon's samples.csv)");
  c->add_option("--truth", o->truth,
                "true geometry YAML: report the true accuracy over a workspace grid instead (command X -> IK of "
                "each --geometry -> FK of the truth)");
  c->add_option("--covariance", o->covariance,
                "with --truth: an identification's report JSON (parameter_covariance, model): add the true accuracy "
                "its parameter covariance predicts (predicted_floor)");
  c->add_option("--frame-covariance", o->frame_covariance,
                "with --covariance: a bb_T_ee file (`stewart survey`, SESSION/bb_T_ee.yaml) whose covariance every "
                "measured pose shares as an error of {B}: drawn into the predicted floor too (needs --layout)");
  c->add_option("--layout", o->layout, "with --frame-covariance: the target layout (its B_T_bb)");
  c->add_option("--grid-min", o->grid_min, "with --truth: at least this many grid poses")->capture_default_str();
  addRangeOptions(*c, o->prange, o->orange);  // with --truth: the grid's box
  c->add_option("--geometry", o->geometries, "geometry YAML files to evaluate (repeat the option)")->required();
  c->add_flag("--all", o->all, "every sample, not only the validation ones");
  c->add_option("--out", o->out, "JSON file (default: stdout)");
  c->callback([o] {
    if (!o->truth.empty()) {
      if (o->grid_min < 1) throw Exit{exit_code::kBadInput, "--grid-min must be >= 1"};
      if (!o->frame_covariance.empty() && (o->covariance.empty() || o->layout.empty()))
        throw Exit{exit_code::kBadInput, "--frame-covariance needs --covariance REPORT.json and --layout LAYOUT.yaml"};
      Mat6 F;  // read before the grid's work, so that a bad file fails at once
      if (!o->frame_covariance.empty()) F = frameCovariance(o->frame_covariance, o->layout);
      const Geometry truth = loadPlatform(o->truth);
      PoseSetSpec spec;
      spec.position_half_range = Vec3(o->prange[0], o->prange[1], o->prange[2]);
      spec.orientation_half_range = Vec3(o->orange[0], o->orange[1], o->orange[2]) * (M_PI / 180.0);
      const std::vector<Pose> grid = accuracyGrid(truth, spec, o->grid_min);
      nlohmann::json out{{"truth", o->truth}, {"grid_poses", grid.size()}};
      nlohmann::json results = nlohmann::json::array();
      for (const std::string& path : o->geometries) {
        const TrueAccuracy a = trueAccuracy(truth, loadPlatform(path), grid);
        nlohmann::json poses = nlohmann::json::array();
        for (std::size_t k = 0; k < a.commanded.size(); ++k)
          poses.push_back({{"t_mm", {a.commanded[k].t[0], a.commanded[k].t[1], a.commanded[k].t[2]}},
                           {"angles_deg", {rad2deg(a.commanded[k].angles[0]), rad2deg(a.commanded[k].angles[1]),
                                           rad2deg(a.commanded[k].angles[2])}},
                           {"reached_minus_commanded", std::vector<double>(a.difference[k].data(), a.difference[k].data() + 6)},
                           {"dP_mm", a.errors[k].dP},
                           {"dPhi_deg", rad2deg(a.errors[k].dPhi)}});
        results.push_back({{"geometry", path}, {"failures", a.failures}, {"stats", toJson(a.stats)}, {"poses", poses}});
        std::fprintf(stderr, "%s: true accuracy over %d poses: mean %.4f / max %.4f / RMS %.4f mm, mean %.5f / max %.5f deg\n",
                     path.c_str(), a.stats.n, a.stats.mean_mm, a.stats.max_mm, a.stats.rms_mm, a.stats.mean_deg,
                     a.stats.max_deg);
      }
      out["results"] = results;
      if (!o->covariance.empty())
        out["predicted_floor"] = predictedFloor(o->covariance, truth, grid, o->frame_covariance.empty() ? nullptr : &F);
      if (o->out.empty()) std::cout << out.dump(2) << "\n";
      else writeOutput(o->out, out.dump(2) + "\n");
      return;
    }
    if (o->data.empty()) throw Exit{exit_code::kBadInput, "give --data DATASET.csv (per-sample errors) or --truth TRUE.yaml (true accuracy)"};
    Dataset d;
    try {
      d = loadDataset(o->data);
    } catch (const ConfigError& e) {
      throw Exit{exit_code::kBadInput, e.what()};
    }
    std::vector<Sample> samples = d.validation;
    if (o->all || samples.empty()) samples.insert(samples.end(), d.calibration.begin(), d.calibration.end());
    if (samples.empty()) throw Exit{exit_code::kBadInput, o->data + ": no samples"};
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
