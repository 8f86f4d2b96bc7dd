// stewart schedule generate | validate: the §3 / Fig. 2 measurement pose set.
#include "common.hpp"

#include "kinematics/inverse_kinematics.hpp"
#include "kinematics/pose_design.hpp"
#include "kinematics/pose_set.hpp"
#include "kinematics/reachable_poses.hpp"
#include "kinematics/true_accuracy.hpp"
#include "kinematics/schedule_io.hpp"

#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>

namespace stewart::cli {

namespace {

bool endsWith(const std::string& s, const std::string& e) {
  return s.size() >= e.size() && s.compare(s.size() - e.size(), e.size(), e) == 0;
}

void printRejected(const std::vector<RejectedPose>& rejected) {
  for (const auto& r : rejected)
    std::fprintf(stderr, "  rejected [%.2f %.2f %.2f mm, %.2f %.2f %.2f deg]: %s\n", r.pose.t[0], r.pose.t[1],
                 r.pose.t[2], rad2deg(r.pose.angles[0]), rad2deg(r.pose.angles[1]), rad2deg(r.pose.angles[2]),
                 r.reason.c_str());
}

struct OptimizeArgs {
  std::string platform, out, criterion = "i", candidate_set = "reachable";
  int candidates = 1000, poses = 24, validation = 30;
  unsigned long long seed = 1;
  double sigma_mm = 0.015, sigma_deg = 0.005, prior_mm = 0, margin = 0.02, reach_mm = 200, reach_deg = 45;
  std::vector<double> prange{50, 50, 30}, orange{10, 10, 10};
};

std::string fmtNumber(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

std::vector<Pose> optimizeCandidates(const Geometry& geo, const OptimizeArgs& op, const PoseSetSpec& spec) {
  if (op.candidate_set == "box") return haltonPoseSet(geo, spec, op.candidates).poses;
  ReachableSpec rs;
  rs.margin = op.margin;
  rs.position_reach_mm = Vec3::Constant(op.reach_mm);
  rs.orientation_reach_rad = Vec3::Constant(deg2rad(op.reach_deg));
  return reachableCandidates(geo, op.candidates, rs);
}

/// The report: the optimised set against uniform sets of the same box (as many poses, and 72) and the
/// Fig. 2 grid, by the first-order prediction over the accuracy grid (what true accuracy measures).
void printComparison(const Geometry& geo, const PoseSetSpec& spec, const std::vector<Pose>& grid,
                     const PoseDesignOptions& po, const DesignQuality& optimised) {
  struct Row {
    std::string label;
    DesignQuality q;
  };
  std::vector<Row> rows{{"optimised", optimised}};
  rows.push_back({"uniform (Halton), " + std::to_string(optimised.poses),
                  evaluatePoseSet(geo, haltonPoseSet(geo, spec, optimised.poses).poses, grid, po)});
  rows.push_back({"uniform (Halton), 72", evaluatePoseSet(geo, haltonPoseSet(geo, spec, 72).poses, grid, po)});
  rows.push_back({"Fig. 2 grid", evaluatePoseSet(geo, gridPoseSet(geo, spec).poses, grid, po)});
  std::printf("  %-24s %6s %19s %9s %21s %9s %13s\n", "pose set", "poses", "cond(J_Sr^-1 J_Pr)", "O1",
              "predicted RMS dP mm", "dPhi deg", "optimised/row");
  for (const Row& r : rows) {
    if (!r.q.failure.empty()) {
      std::printf("  %-24s %6d   %s\n", r.label.c_str(), r.q.poses, r.q.failure.c_str());
      continue;
    }
    std::printf("  %-24s %6d %19.4g %9.4g %21.5f %9.5f %12.3fx\n", r.label.c_str(), r.q.poses,
                r.q.condition_number, r.q.O1, r.q.predicted_rms_mm, r.q.predicted_rms_deg,
                optimised.predicted_rms_mm / r.q.predicted_rms_mm);
  }
  char prior[64] = "";
  if (po.prior_sigma_mm > 0) std::snprintf(prior, sizeof prior, ", prior %.4g mm", po.prior_sigma_mm);
  std::printf("  predicted from sigma %.4g mm / %.4g deg%s over %zu workspace grid poses (first order; the uniform "
              "sets and the grid lie in the box)\n",
              po.sigma_mm, rad2deg(po.sigma_rad), prior, grid.size());
}

void runOptimize(const OptimizeArgs& op) {
  const Geometry geo = loadPlatform(op.platform);
  if (op.poses < 7 || op.candidates < op.poses)
    throw Exit{exit_code::kBadInput, "need --poses >= 7 (42 unknowns, 6 equations per pose) and --candidates >= --poses"};
  if (!(op.sigma_mm > 0) || !(op.sigma_deg > 0)) throw Exit{exit_code::kBadInput, "--sigma-mm and --sigma-deg must be > 0"};
  if (!(op.prior_mm >= 0)) throw Exit{exit_code::kBadInput, "--prior-mm must be >= 0"};
  if (!(op.margin >= 0 && op.margin < 1)) throw Exit{exit_code::kBadInput, "--margin must be in [0, 1)"};
  if (!(op.reach_mm > 0) || !(op.reach_deg > 0)) throw Exit{exit_code::kBadInput, "--reach-mm and --reach-deg must be > 0"};
  if (op.criterion != "i" && op.criterion != "d") throw Exit{exit_code::kBadInput, "--criterion must be i or d"};
  if (op.candidate_set != "reachable" && op.candidate_set != "box")
    throw Exit{exit_code::kBadInput, "--candidate-set must be reachable or box"};
  PoseSetSpec spec;
  spec.position_half_range = Vec3(op.prange[0], op.prange[1], op.prange[2]);
  spec.orientation_half_range = Vec3(op.orange[0], op.orange[1], op.orange[2]) * (M_PI / 180.0);
  const std::vector<Pose> cand = optimizeCandidates(geo, op, spec);
  if (static_cast<int>(cand.size()) < op.poses)
    throw Exit{exit_code::kFailed, "only " + std::to_string(cand.size()) + " candidate poses are inside the workspace"};
  PoseDesignOptions po;
  po.criterion = op.criterion == "d" ? DesignCriterion::DOptimal : DesignCriterion::IOptimal;
  po.sigma_mm = op.sigma_mm;
  po.sigma_rad = deg2rad(op.sigma_deg);
  po.prior_sigma_mm = op.prior_mm;
  const std::vector<Pose> grid = accuracyGrid(geo, spec);
  const PoseDesign d = optimisePoseSet(geo, cand, op.poses, grid, po);
  if (!d.quality.failure.empty()) throw Exit{exit_code::kFailed, d.quality.failure};
  Schedule s;
  s.platform = geo.name;
  for (int k : d.chosen) s.calibration.push_back(cand[static_cast<std::size_t>(k)]);
  std::mt19937_64 rng(op.seed);
  s.validation = randomWorkspacePoses(geo, spec, op.validation, rng);
  std::ostringstream how;
  how << toString(po.criterion) << " pose set: " << s.calibration.size() << " of " << cand.size()
      << (op.candidate_set == "box" ? " Halton candidates in the box"
                                    : " candidates on the reachable workspace's boundary (within +/-" +
                                          fmtNumber(op.reach_mm) + " mm, " + fmtNumber(op.reach_deg) + " deg)")
      << " (" << d.exchange_passes << " exchange passes, " << d.swaps << " exchanges), " << s.validation.size()
      << " random validation poses (seed " << op.seed << "), accuracy box position +/-" << op.prange[0] << "/"
      << op.prange[1] << "/" << op.prange[2] << " mm, orientation +/-" << op.orange[0] << "/" << op.orange[1] << "/"
      << op.orange[2] << " deg about home";
  if (op.prior_mm > 0) how << ", prior " << op.prior_mm << " mm";
  s.generator = how.str();
  writeOutput(op.out, endsWith(op.out, ".csv") ? scheduleToCsv(s) : scheduleToYaml(s));
  std::printf("wrote %s: %s\n", op.out.c_str(), s.generator.c_str());
  printComparison(geo, spec, grid, po, d.quality);
}

}  // namespace

void registerSchedule(CLI::App& app) {
  CLI::App* sched = app.add_subcommand("schedule", "Measurement pose sets (§3, Fig. 2)");
  sched->require_subcommand(1);

  struct Gen {
    std::string platform, out;
    int poses = 72, validation = 30;
    unsigned long long seed = 1;
    std::vector<double> prange{50, 50, 30}, orange{10, 10, 10};
    std::vector<int> pnodes{2, 2, 2}, onodes{2, 2, 2};
    bool no_centre = false;
  };
  auto g = std::make_shared<Gen>();
  CLI::App* gen = sched->add_subcommand("generate", "Write a calibration pose set (+ held-out validation poses)");
  addPlatformOption(*gen, g->platform);
  gen->add_option("--poses", g->poses, "Calibration poses; the grid when it matches the node counts, else Halton")
      ->capture_default_str();
  gen->add_option("--validation", g->validation, "Random held-out validation poses")->capture_default_str();
  gen->add_option("--seed", g->seed, "Seed for the validation poses")->capture_default_str();
  addRangeOptions(*gen, g->prange, g->orange);
  gen->add_option("--position-nodes", g->pnodes, "Grid nodes per position axis")->expected(3)->capture_default_str();
  gen->add_option("--orientation-nodes", g->onodes, "Grid nodes per orientation axis")
      ->expected(3)
      ->capture_default_str();
  gen->add_flag("--no-centre", g->no_centre, "Do not add the home position as a position node");
  gen->add_option("--out", g->out, "Output file: .yaml (for the daemon) or .csv")->required();
  gen->callback([g] {
    const Geometry geo = loadPlatform(g->platform);
    if (g->poses < 1 || g->validation < 0) throw Exit{exit_code::kBadInput, "--poses must be >= 1 and --validation >= 0"};
    PoseSetSpec spec;
    spec.position_half_range = Vec3(g->prange[0], g->prange[1], g->prange[2]);
    spec.orientation_half_range = Vec3(g->orange[0], g->orange[1], g->orange[2]) * (M_PI / 180.0);
    for (int k = 0; k < 3; ++k) {
      if (g->pnodes[k] < 1 || g->onodes[k] < 1) throw Exit{exit_code::kBadInput, "node counts must be >= 1"};
      spec.position_nodes[k] = g->pnodes[k];
      spec.orientation_nodes[k] = g->onodes[k];
    }
    spec.position_centre = !g->no_centre;
    const PoseSet set = measurementPoseSet(geo, spec, g->poses);
    if (!set.rejected.empty()) {
      std::fprintf(stderr, "%zu pose(s) outside the workspace of '%s' were left out:\n", set.rejected.size(),
                   geo.name.c_str());
      printRejected(set.rejected);
    }
    if (static_cast<int>(set.poses.size()) < 7)
      throw Exit{exit_code::kFailed, "only " + std::to_string(set.poses.size()) + " poses are inside the workspace; at least 7 needed"};
    std::mt19937_64 rng(g->seed);
    Schedule s;
    s.platform = geo.name;
    s.calibration = set.poses;
    s.validation = randomWorkspacePoses(geo, spec, g->validation, rng);
    std::ostringstream how;
    how << (g->poses == spec.gridSize() ? "grid" : "halton") << " pose set: " << s.calibration.size()
        << " calibration poses (" << set.rejected.size() << " rejected), " << s.validation.size()
        << " random validation poses (seed " << g->seed << "), position +/-" << g->prange[0] << "/" << g->prange[1]
        << "/" << g->prange[2] << " mm, orientation +/-" << g->orange[0] << "/" << g->orange[1] << "/"
        << g->orange[2] << " deg about home";
    s.generator = how.str();
    writeOutput(g->out, endsWith(g->out, ".csv") ? scheduleToCsv(s) : scheduleToYaml(s));
    std::printf("wrote %s: %s\n", g->out.c_str(), s.generator.c_str());
  });

  auto op = std::make_shared<OptimizeArgs>();
  CLI::App* opt = sched->add_subcommand(
      "optimize", "Choose --poses of --candidates workspace-checked poses (I- or D-optimal), same schedule format");
  addPlatformOption(*opt, op->platform);
  opt->add_option("--candidates", op->candidates,
                  "Candidate poses: rays to the workspace boundary (reachable) or Halton poses (box)")
      ->capture_default_str();
  opt->add_option("--candidate-set", op->candidate_set,
                  "reachable: the platform's whole reachable workspace (legs' strokes, joint cones, clearance); "
                  "box: Halton poses in the position/orientation box")
      ->capture_default_str();
  opt->add_option("--margin", op->margin, "reachable: fraction of each ray kept clear of the workspace boundary")
      ->capture_default_str();
  opt->add_option("--reach-mm", op->reach_mm,
                  "reachable: search no further than this from home per position axis (e.g. the cameras' view)")
      ->capture_default_str();
  opt->add_option("--reach-deg", op->reach_deg, "reachable: likewise per angle (deg)")->capture_default_str();
  opt->add_option("--poses", op->poses, "Poses to choose")->capture_default_str();
  opt->add_option("--criterion", op->criterion,
                  "i: I-optimal (mean predicted pose variance over the workspace grid), d: D-optimal (log det)")
      ->capture_default_str();
  opt->add_option("--sigma-mm", op->sigma_mm, "Measurement sigma per position axis (mm)")->capture_default_str();
  opt->add_option("--sigma-deg", op->sigma_deg, "Measurement sigma per angle (deg)")->capture_default_str();
  opt->add_option("--prior-mm", op->prior_mm, "Prior of the identification (as stewart identify --prior-mm): "
                                              "information M + prior^-1; 0: none")
      ->capture_default_str();
  opt->add_option("--validation", op->validation, "Random held-out validation poses")->capture_default_str();
  opt->add_option("--seed", op->seed, "Seed for the validation poses")->capture_default_str();
  addRangeOptions(*opt, op->prange, op->orange);
  opt->add_option("--out", op->out, "Output file: .yaml (for the daemon) or .csv")->required();
  opt->callback([op] { runOptimize(*op); });

  struct Val {
    std::string platform, file;
  };
  auto v = std::make_shared<Val>();
  CLI::App* val = sched->add_subcommand("validate", "Check every pose of a schedule file against the workspace");
  addPlatformOption(*val, v->platform);
  val->add_option("FILE", v->file, "Schedule YAML")->required();
  val->callback([v] {
    const Geometry geo = loadPlatform(v->platform);
    Schedule s;
    try {
      s = loadSchedule(v->file);
    } catch (const std::exception& e) {
      throw Exit{exit_code::kBadInput, e.what()};
    }
    int bad = 0;
    auto check = [&](const std::vector<Pose>& poses, const char* set) {
      for (std::size_t k = 0; k < poses.size(); ++k) {
        const WorkspaceCheck c = checkWorkspace(geo, poses[k]);
        if (!c.ok()) {
          ++bad;
          std::fprintf(stderr, "%s pose %zu: %s\n", set, k, describe(geo, c).c_str());
        }
      }
    };
    check(s.calibration, "calibration");
    check(s.validation, "validation");
    std::printf("%s: %zu calibration + %zu validation poses, %d outside the workspace of '%s'\n", v->file.c_str(),
                s.calibration.size(), s.validation.size(), bad, geo.name.c_str());
    if (bad) throw Exit{exit_code::kFailed, ""};
  });
}

}  // namespace stewart::cli
