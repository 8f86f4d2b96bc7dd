// stewart schedule generate | validate: the §3 / Fig. 2 measurement pose set.
#include "common.hpp"

#include "kinematics/inverse_kinematics.hpp"
#include "kinematics/pose_set.hpp"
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
  gen->add_option("--position-range", g->prange, "±X ±Y ±Z (mm) about home")->expected(3)->capture_default_str();
  gen->add_option("--orientation-range-deg", g->orange, "±ALPHA ±BETA ±GAMMA (deg) about home")
      ->expected(3)
      ->capture_default_str();
  gen->add_option("--position-nodes", g->pnodes, "Grid nodes per position axis")->expected(3)->capture_default_str();
  gen->add_option("--orientation-nodes", g->onodes, "Grid nodes per orientation axis")
      ->expected(3)
      ->capture_default_str();
  gen->add_flag("--no-centre", g->no_centre, "Do not add the home position as a position node");
  gen->add_option("--out", g->out, "Output file: .yaml (for the daemon) or .csv")->required();
  gen->callback([g] {
    const Geometry geo = loadPlatform(g->platform);
    if (g->poses < 1 || g->validation < 0) throw Exit{2, "--poses must be >= 1 and --validation >= 0"};
    PoseSetSpec spec;
    spec.position_half_range = Vec3(g->prange[0], g->prange[1], g->prange[2]);
    spec.orientation_half_range = Vec3(g->orange[0], g->orange[1], g->orange[2]) * (M_PI / 180.0);
    for (int k = 0; k < 3; ++k) {
      if (g->pnodes[k] < 1 || g->onodes[k] < 1) throw Exit{2, "node counts must be >= 1"};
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
      throw Exit{1, "only " + std::to_string(set.poses.size()) + " poses are inside the workspace; at least 7 needed"};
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
      throw Exit{2, e.what()};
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
    if (bad) throw Exit{1, ""};
  });
}

}  // namespace stewart::cli
