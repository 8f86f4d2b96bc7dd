// Benchmarks of kinematics/ (not tests): FK solve and a complete 72-pose
// identification on one core. Goals ([K1]): FK ≤ 5 µs, identification ≤ 10 ms.
// [K2]: robust estimation + model check on 72 poses ≤ 10 ms, the 48-parameter
// model likewise; and the K2 figures: true accuracy (command X → IK of the
// identified geometry → FK of the truth, 576-pose workspace grid) of the real-rig
// cases — clean, 3 gross outliers, ±0.2 % leg scale errors, 20 poses, a prior,
// 24 optimised poses — over seeded datasets (truth = nominal ± 1.5 mm on all 42
// parameters, noise 15 µm / 0.005°).
// Usage: build/bin/bench_kinematics [--quick]
#include "kinematics/geometry_yaml.hpp"
#include "kinematics/pose_design.hpp"
#include "kinematics/reachable_poses.hpp"
#include "kinematics/simulation.hpp"
#include "kinematics/synthetic_rig.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

using namespace stewart;
using Clock = std::chrono::steady_clock;

namespace {

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(p * (v.size() - 1))];
}

void benchRobust(const Geometry& g, bool quick) {
  SyntheticRigOptions ro;
  ro.outliers = 3;
  const SyntheticRig rig = makeSyntheticRig(g, ro);
  struct Case {
    const char* label;
    IdentificationOptions opt;
  };
  for (const Case& c : {Case{"paper, least squares (--robust none)", knownNoiseOptions(RobustLoss::None)},
                        Case{"paper, huber + rejection + model check", knownNoiseOptions(RobustLoss::Huber)},
                        Case{"paper+scale (48), huber + model check", knownNoiseOptions(RobustLoss::Huber, "paper+scale")}}) {
    IdentificationWorkspace iws;
    std::vector<double> ms;
    IdentificationSummary s;
    for (int k = 0; k < (quick ? 5 : 50); ++k) {
      const auto a = Clock::now();
      s = identify(g, rig.calibration, c.opt, iws);
      ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - a).count());
    }
    std::printf("identification, 72 poses (3 outliers), %-40s p50 %.2f ms  min %.2f ms  max %.2f ms  (%zu iterations, %zu rejected)\n",
                c.label, percentile(ms, 0.5), percentile(ms, 0.0), percentile(ms, 1.0), s.history.size(), s.rejected.size());
  }
}

struct Row {
  std::vector<double> mean_um, max_um;
  int ok = 0, runs = 0;
  void add(const SyntheticCalibration& c, bool good) {
    mean_um.push_back(c.accuracy.stats.mean_mm * 1e3);
    max_um.push_back(c.accuracy.stats.max_mm * 1e3);
    ok += good;
    ++runs;
  }
  double mean(const std::vector<double>& v) const {
    double s = 0;
    for (double x : v) s += x;
    return v.empty() ? 0 : s / static_cast<double>(v.size());
  }
  void print(const char* label, const char* what) const {
    std::printf("  %-44s %7.1f / %6.1f um   %s %d/%d\n", label, mean(mean_um), mean(max_um), what, ok, runs);
  }
};

/// The K2 table over seeds 1..n (means over seeds of the per-dataset mean and max error).
void k2Figures(const Geometry& g, int seeds) {
  const std::vector<Pose> grid = accuracyGrid(g);
  std::printf("\nK2 true accuracy over %zu workspace poses, %d seeded datasets (72 poses unless stated):\n",
              grid.size(), seeds);
  Row clean_ls, clean_rob, outl_ls, outl_rob, scale_paper, scale_ext, p20, prior, prior20, uni24;
  int false_rej = 0, inadequate_clean = 0;
  double worst_prior_ratio = 0, worst_prior20_ratio = 0, worst_noprior20 = 0, worst_prior_acc = 0, worst_prior20_acc = 0;
  for (int seed = 1; seed <= seeds; ++seed) {
    SyntheticRigOptions ro;
    ro.seed = static_cast<std::uint64_t>(seed);
    const auto c0 = calibrateSynthetic(g, ro, knownNoiseOptions(RobustLoss::None), grid);
    const auto c1 = calibrateSynthetic(g, ro, knownNoiseOptions(RobustLoss::Huber), grid);
    clean_ls.add(c0, c0.summary.model_check.adequate);
    clean_rob.add(c1, c1.summary.rejected.empty());
    false_rej += static_cast<int>(c1.summary.rejected.size());
    inadequate_clean += !c1.summary.model_check.adequate;
    SyntheticRigOptions ro_out = ro;
    ro_out.outliers = 3;
    const auto o0 = calibrateSynthetic(g, ro_out, knownNoiseOptions(RobustLoss::None), grid);
    const auto o1 = calibrateSynthetic(g, ro_out, knownNoiseOptions(RobustLoss::Huber), grid);
    outl_ls.add(o0, !o0.summary.model_check.adequate);
    outl_rob.add(o1, o1.summary.rejected == o1.rig.outlier_indices);
    SyntheticRigOptions ro_k = ro;
    ro_k.scale_error = 0.002;
    const auto k0 = calibrateSynthetic(g, ro_k, knownNoiseOptions(RobustLoss::Huber), grid);
    const auto k1 = calibrateSynthetic(g, ro_k, knownNoiseOptions(RobustLoss::Huber, "paper+scale"), grid);
    scale_paper.add(k0, !k0.summary.model_check.adequate && k0.summary.model_check.largest_systematic == "leg scale");
    scale_ext.add(k1, k1.summary.model_check.adequate);
    SyntheticRigOptions ro20 = ro;
    ro20.poses = 20;
    const auto t0 = calibrateSynthetic(g, ro20, knownNoiseOptions(RobustLoss::Huber), grid);
    p20.add(t0, t0.summary.converged);
    IdentificationOptions po = knownNoiseOptions(RobustLoss::Huber);
    po.prior_sigma_mm = 1.5;
    const auto pr = calibrateSynthetic(g, ro, po, grid);
    const auto pr20 = calibrateSynthetic(g, ro20, po, grid);
    const double r1 = pr.summary.delta_zeta.cwiseAbs().maxCoeff() / 1.5,
                 r20 = pr20.summary.delta_zeta.cwiseAbs().maxCoeff() / 1.5;
    worst_prior_ratio = std::max(worst_prior_ratio, r1);
    worst_prior20_ratio = std::max(worst_prior20_ratio, r20);
    worst_noprior20 = std::max(worst_noprior20, t0.summary.delta_zeta.cwiseAbs().maxCoeff() / 1.5);
    prior.add(pr, r1 <= 3 && pr.accuracy.stats.mean_mm <= c1.accuracy.stats.mean_mm * 1.02);
    worst_prior_acc = std::max(worst_prior_acc, pr.accuracy.stats.mean_mm / c1.accuracy.stats.mean_mm);
    worst_prior20_acc = std::max(worst_prior20_acc, pr20.accuracy.stats.mean_mm / t0.accuracy.stats.mean_mm);
    prior20.add(pr20, r20 <= 3 && pr20.accuracy.stats.mean_mm <= t0.accuracy.stats.mean_mm * 1.02);
    SyntheticRigOptions rou = ro;
    rou.poses = 24;
    uni24.add(calibrateSynthetic(g, rou, knownNoiseOptions(RobustLoss::Huber), grid), true);
  }
  std::printf("  case                                          mean / max true error   check\n");
  clean_ls.print("clean, least squares, known sigma", "adequate");
  clean_rob.print("clean, huber (default)", "no rejection");
  outl_ls.print("3 outliers of 1.7 mm, least squares", "inadequate");
  outl_rob.print("3 outliers of 1.7 mm, huber", "exactly the 3 rejected");
  scale_paper.print("+/-0.2 % leg scale, --model paper", "inadequate + 'leg scale'");
  scale_ext.print("+/-0.2 % leg scale, --model paper+scale", "adequate");
  p20.print("20 poses (Halton), huber", "converged");
  prior.print("clean, huber, prior 1.5 mm", "|d|<=3 sigma, not worse");
  prior20.print("20 poses, huber, prior 1.5 mm", "|d|<=3 sigma, not worse");
  uni24.print("24 uniform poses (Halton), huber", "-");
  std::printf("  false rejections in clean datasets: %d of %d samples; clean datasets judged inadequate: %d of %d\n",
              false_rej, 72 * seeds, inadequate_clean, seeds);
  std::printf("  largest |identified| / prior sigma: 72 poses %.2f, 20 poses %.2f (without prior %.2f)\n",
              worst_prior_ratio, worst_prior20_ratio, worst_noprior20);
  std::printf("  worst (mean true error with prior) / (without), per dataset: 72 poses %.3f, 20 poses %.3f\n",
              worst_prior_acc, worst_prior20_acc);
}

/// One pose set of the design table: its poses, and per seed the true accuracy of a calibration with it.
struct DesignRow {
  const char* label;
  std::vector<Pose> poses;
  DesignQuality predicted;
  std::vector<double> mean_um, max_um;
};

double average(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0 : s / static_cast<double>(v.size());
}

/// [K2] acceptance "24 optimised poses reach the true accuracy of 72 uniform ones within 1.2x": the same
/// seeded truths (nominal +/- 1.5 mm) calibrated from each pose set, huber, known sigma.
void poseDesignFigures(const Geometry& g, int seeds, int rays) {
  const PoseSetSpec spec;
  const std::vector<Pose> grid = accuracyGrid(g, spec);
  const ReachableSpec reach;
  const auto t0 = Clock::now();
  const std::vector<Pose> cand = reachableCandidates(g, rays, reach);
  const PoseDesign opt = optimisePoseSet(g, cand, 24, grid);
  const double design_s = std::chrono::duration<double>(Clock::now() - t0).count();
  const std::vector<Pose> box_cand = designCandidates(g, spec, 500);
  const PoseDesign opt_box = optimisePoseSet(g, box_cand, 24, grid);
  PoseSetSpec whole = spec;  // uniform over the region the reachable candidates come from
  whole.position_half_range = reach.position_reach_mm;
  whole.orientation_half_range = reach.orientation_reach_rad;
  std::mt19937_64 rng(99);
  std::vector<DesignRow> rows;
  rows.push_back({"72 Fig. 2 grid (corners of the box)", gridPoseSet(g, spec).poses, {}, {}, {}});
  rows.push_back({"72 uniform, Halton in the box", haltonPoseSet(g, spec, 72).poses, {}, {}, {}});
  rows.push_back({"72 uniform, random in the box", randomWorkspacePoses(g, spec, 72, rng), {}, {}, {}});
  rows.push_back({"72 uniform, Halton in the reachable set", haltonPoseSet(g, whole, 72).poses, {}, {}, {}});
  rows.push_back({"24 I-optimal of the reachable set", {}, {}, {}, {}});
  for (int k : opt.chosen) rows.back().poses.push_back(cand[static_cast<std::size_t>(k)]);
  rows.push_back({"24 I-optimal of the box candidates", {}, {}, {}, {}});
  for (int k : opt_box.chosen) rows.back().poses.push_back(box_cand[static_cast<std::size_t>(k)]);
  for (DesignRow& r : rows) {
    r.predicted = evaluatePoseSet(g, r.poses, grid);
    for (int seed = 1; seed <= seeds; ++seed) {
      SyntheticRigOptions ro;
      ro.seed = static_cast<std::uint64_t>(seed);
      ro.commanded = r.poses;
      const auto c = calibrateSynthetic(g, ro, knownNoiseOptions(RobustLoss::Huber), grid);
      r.mean_um.push_back(c.summary.converged ? c.accuracy.stats.mean_mm * 1e3 : NAN);
      r.max_um.push_back(c.summary.converged ? c.accuracy.stats.max_mm * 1e3 : NAN);
    }
  }
  std::printf("\nK2 pose sets: 24 optimised vs 72 uniform, true accuracy over %zu grid poses, seeds 1..%d "
              "(%zu reachable candidates from %d rays, design %.2f s wall, %d exchange passes)\n",
              grid.size(), seeds, cand.size(), rays, design_s, opt.exchange_passes);
  std::printf("  %-42s %5s %9s %13s %17s %17s %18s\n", "pose set", "poses", "pred RMS", "mean / max", "24 opt / this",
              "worst seed ratio", "cond");
  const DesignRow& o = rows[4];
  for (const DesignRow& r : rows) {
    double worst = 0;
    for (int k = 0; k < seeds; ++k) worst = std::max(worst, o.mean_um[static_cast<std::size_t>(k)] / r.mean_um[static_cast<std::size_t>(k)]);
    std::printf("  %-42s %5zu %6.2f um %5.2f / %5.1f um %17.3f %17.3f %18.4g\n", r.label, r.poses.size(),
                r.predicted.predicted_rms_mm * 1e3, average(r.mean_um), average(r.max_um),
                average(o.mean_um) / average(r.mean_um), worst, r.predicted.condition_number);
  }
}

}  // namespace

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
  const Geometry g = loadGeometry(STEWART_CONFIG_DIR "/platforms/reference.yaml");
  PoseSetSpec spec;
  std::mt19937_64 rng(1);
  const auto poses = randomWorkspacePoses(g, spec, quick ? 1000 : 20000, rng);
  std::vector<LegVector> random_q;
  for (const Pose& p : poses) random_q.push_back(inverseKinematics(g, p).q);

  // A smooth 1 kHz trajectory, for FK seeded with the previous solution (tracking).
  std::vector<LegVector> traj;
  for (int k = 0; k < (quick ? 1000 : 20000); ++k) {
    const double s = k * 1e-3;
    const Pose p{g.home.t + Vec3(40 * std::sin(0.7 * s), 40 * std::cos(0.5 * s), 25 * std::sin(1.1 * s)),
                 Vec3(0.15 * std::sin(0.9 * s), 0.15 * std::cos(0.6 * s), 0.15 * std::sin(0.4 * s))};
    traj.push_back(inverseKinematics(g, p).q);
  }

  // FK from home (the worst seed) on random poses, then tracking along the trajectory.
  FkWorkspace ws;
  for (int pass = 0; pass < 2; ++pass) {
    const std::vector<LegVector>& q = pass == 0 ? random_q : traj;
    std::vector<double> us;
    int iters = 0;
    Pose seed = g.home;
    const auto t0 = Clock::now();
    for (std::size_t k = 0; k < q.size(); ++k) {
      const auto a = Clock::now();
      const FkResult r = forwardKinematics(g, q[k], pass == 0 ? g.home : seed, ws);
      us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - a).count());
      iters += r.iterations;
      if (pass == 1) seed = r.pose;
    }
    const double total = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
    std::printf("FK %-28s n=%zu  mean %.2f us  p50 %.2f us  p99 %.2f us  (%.2f iterations avg)\n",
                pass == 0 ? "random poses, from home:" : "1 kHz trajectory, tracking:", q.size(), total / q.size(),
                percentile(us, 0.5), percentile(us, 0.99), double(iters) / q.size());
  }

  // Identification: 72 poses, noise-free and with the paper's noise level.
  for (const double noise : {0.0, 0.015}) {
    SimulationOptions o;
    o.noise_mm = noise;
    o.noise_rad = deg2rad(noise / 3.0);
    o.validation = 0;
    const SimulationReport rep = simulateIdentification(g, o);
    std::vector<Sample> samples;
    std::mt19937_64 nr(7);
    std::normal_distribution<double> n(0, 1);
    for (const Pose& X : rep.pose_set.poses) {
      Sample s;
      s.q = inverseKinematics(g, X).q;
      s.measured = forwardKinematics(rep.truth, s.q, X).pose;
      for (int k = 0; k < 3; ++k) s.measured.t[k] += noise * n(nr);
      samples.push_back(s);
    }
    IdentificationWorkspace iws;
    std::vector<double> ms;
    int iterations = 0;
    for (int rep_i = 0; rep_i < (quick ? 5 : 50); ++rep_i) {
      const auto a = Clock::now();
      const IdentificationSummary s = identify(g, samples, {}, iws);
      ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - a).count());
      iterations = s.iterations;
    }
    std::printf("identification, 72 poses, noise %.3f mm: p50 %.2f ms  min %.2f ms  max %.2f ms  (%d iterations)\n",
                noise, percentile(ms, 0.5), percentile(ms, 0.0), percentile(ms, 1.0), iterations);
  }
  benchRobust(g, quick);
  k2Figures(g, quick ? 3 : 20);
  poseDesignFigures(g, quick ? 5 : 20, quick ? 500 : 2000);
  return 0;
}
