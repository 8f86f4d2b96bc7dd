// [K2] acceptance: identification that survives a real rig, judged by the true
// accuracy (command X → IK of the identified geometry → FK of the truth) over the
// 576-pose workspace grid, on seeded synthetic rigs (truth = nominal ± 1.5 mm on
// all 42 parameters, noise 15 µm / 0.005°, 72 poses of Fig. 2).
#include "kinematics/chi2.hpp"
#include "kinematics/holdout.hpp"
#include "kinematics/synthetic_rig.hpp"
#include "test_support.hpp"

#include <catch2/catch.hpp>

#include <algorithm>

using namespace stewart;

namespace {

SyntheticRigOptions rigOptions(int seed) {
  SyntheticRigOptions o;
  o.seed = static_cast<std::uint64_t>(seed);
  return o;
}

}  // namespace

TEST_CASE("chi2 tail and quantile match tabulated values") {
  CHECK(chi2Quantile(0.95, 6) == Approx(12.5916).epsilon(1e-5));
  CHECK(chi2Quantile(0.999, 6) == Approx(22.4577).epsilon(1e-5));
  CHECK(chi2UpperTail(12.5916, 6) == Approx(0.05).epsilon(1e-4));
  CHECK(chi2UpperTail(5.3481, 6) == Approx(0.5).epsilon(1e-4));  // the median used for the robust scale
  CHECK(chi2UpperTail(390, 390) == Approx(0.4905).epsilon(2e-3));
  CHECK(chi2UpperTail(500, 390) == Approx(1.35e-4).epsilon(0.02));  // Wilson-Hilferty: 1.35e-4
}

TEST_CASE("clean data: robust default within 1.1x of least squares with known sigma, no false rejection in 20 seeds") {
  const Geometry g = test::reference();
  const std::vector<Pose> grid = accuracyGrid(g);
  REQUIRE(grid.size() >= 400);
  int rejected = 0, inadequate = 0;
  for (int seed = 1; seed <= 20; ++seed) {
    const auto ls = calibrateSynthetic(g, rigOptions(seed), knownNoiseOptions(RobustLoss::None), grid);
    const auto rob = calibrateSynthetic(g, rigOptions(seed), IdentificationOptions(knownNoiseOptions(RobustLoss::Huber)), grid);
    INFO("seed " << seed << ": LS " << ls.accuracy.stats.mean_mm << " mm, robust " << rob.accuracy.stats.mean_mm);
    REQUIRE(rob.summary.converged);
    CHECK(rob.accuracy.stats.mean_mm <= 1.1 * ls.accuracy.stats.mean_mm);
    CHECK(rob.accuracy.stats.max_mm <= 1.1 * ls.accuracy.stats.max_mm);
    CHECK(rob.accuracy.failures == 0);
    rejected += static_cast<int>(rob.summary.rejected.size());
    inadequate += !rob.summary.model_check.adequate;
    CHECK(rob.summary.model_check.available);
  }
  CHECK(rejected == 0);    // false-rejection rate 0 of 1440 samples
  CHECK(inadequate <= 1);  // alpha = 0.001 per dataset
}

TEST_CASE("3 gross outliers of 72: all three rejected, true accuracy within 1.25x of the clean case") {
  const Geometry g = test::reference();
  const std::vector<Pose> grid = accuracyGrid(g);
  for (int seed = 1; seed <= 5; ++seed) {
    SyntheticRigOptions o = rigOptions(seed);
    const auto clean = calibrateSynthetic(g, o, knownNoiseOptions(RobustLoss::Huber), grid);
    o.outliers = 3;
    const auto bad = calibrateSynthetic(g, o, knownNoiseOptions(RobustLoss::Huber), grid);
    const auto plain = calibrateSynthetic(g, o, knownNoiseOptions(RobustLoss::None), grid);
    INFO("seed " << seed << ": clean " << clean.accuracy.stats.mean_mm << ", outliers " << bad.accuracy.stats.mean_mm
                 << ", without robust " << plain.accuracy.stats.mean_mm);
    CHECK(bad.summary.rejected == bad.rig.outlier_indices);
    CHECK(bad.accuracy.stats.mean_mm <= 1.25 * clean.accuracy.stats.mean_mm);
    CHECK(plain.accuracy.stats.mean_mm > 3 * clean.accuracy.stats.mean_mm);  // what robustness buys
    CHECK_FALSE(plain.summary.model_check.adequate);
    for (int k : bad.rig.outlier_indices) {
      const SampleResidual& r = bad.summary.sample_residuals[static_cast<std::size_t>(k)];
      CHECK(r.rejected);
      CHECK(r.weight == 0);
      CHECK(r.reason.find("outlier") != std::string::npos);
    }
    CHECK(bad.summary.FullReport().find("Per-sample residuals") != std::string::npos);
  }
}

TEST_CASE("+/-0.2 % leg scale errors: paper model inadequate naming 'leg scale', paper+scale adequate, near clean") {
  const Geometry g = test::reference();
  const std::vector<Pose> grid = accuracyGrid(g);
  for (int seed = 1; seed <= 3; ++seed) {
    SyntheticRigOptions o = rigOptions(seed);
    const auto clean = calibrateSynthetic(g, o, knownNoiseOptions(RobustLoss::Huber), grid);
    o.scale_error = 0.002;
    const auto paper = calibrateSynthetic(g, o, knownNoiseOptions(RobustLoss::Huber), grid);
    const auto ext = calibrateSynthetic(g, o, knownNoiseOptions(RobustLoss::Huber, "paper+scale"), grid);
    INFO("seed " << seed << ": clean " << clean.accuracy.stats.mean_mm << ", paper " << paper.accuracy.stats.mean_mm
                 << ", paper+scale " << ext.accuracy.stats.mean_mm);
    CHECK_FALSE(paper.summary.model_check.adequate);
    CHECK(paper.summary.model_check.largest_systematic == "leg scale");
    CHECK(ext.summary.model_check.adequate);
    CHECK(ext.summary.rejected.empty());
    CHECK(ext.accuracy.stats.mean_mm <= 1.25 * clean.accuracy.stats.mean_mm);
    REQUIRE(ext.summary.delta_params.size() == 48);
    for (int i = 0; i < kLegs; ++i) CHECK(ext.summary.delta_params[kParams + i] == Approx(ext.rig.truth.k[i]).margin(2e-4));
    CHECK(ext.summary.identified.k[0] == ext.summary.delta_params[kParams]);
  }
}

TEST_CASE("prior of 1.5 mm: no parameter beyond 3 sigma of the prior, pose accuracy not worse") {
  const Geometry g = test::reference();
  const std::vector<Pose> grid = accuracyGrid(g);
  for (int poses : {72, 20}) {
    for (int seed = 1; seed <= 3; ++seed) {
      SyntheticRigOptions o = rigOptions(seed);
      o.poses = poses;
      IdentificationOptions with = knownNoiseOptions(RobustLoss::Huber);
      with.prior_sigma_mm = 1.5;
      const auto a = calibrateSynthetic(g, o, knownNoiseOptions(RobustLoss::Huber), grid);
      const auto b = calibrateSynthetic(g, o, with, grid);
      INFO(poses << " poses, seed " << seed << ": max |d| " << a.summary.delta_zeta.cwiseAbs().maxCoeff() << " -> "
                 << b.summary.delta_zeta.cwiseAbs().maxCoeff() << " mm; accuracy " << a.accuracy.stats.mean_mm
                 << " -> " << b.accuracy.stats.mean_mm);
      REQUIRE(b.summary.converged);
      CHECK(b.summary.delta_zeta.cwiseAbs().maxCoeff() <= 3 * 1.5);
      CHECK(b.accuracy.stats.mean_mm <= 1.01 * a.accuracy.stats.mean_mm);
      CHECK((b.summary.std_dev.array() <= 1.5 + 1e-9).all());  // the posterior is never wider than the prior
    }
  }
}

TEST_CASE("robust weighting that leaves fewer than min_poses, or a prior without sigmas, fails with a reason") {
  const Geometry g = test::reference();
  SyntheticRigOptions o = rigOptions(1);
  o.outliers = 3;
  const SyntheticRig rig = makeSyntheticRig(g, o);
  IdentificationOptions opt = knownNoiseOptions(RobustLoss::Huber);
  opt.min_poses = 70;
  IdentificationSummary s = identify(g, rig.calibration, opt);
  CHECK_FALSE(s.converged);
  CHECK(s.termination.find("only 69 usable poses after rejecting 3 outlier(s)") != std::string::npos);
  IdentificationOptions p;
  p.prior_sigma_mm = 1.5;
  s = identify(g, rig.calibration, p);
  CHECK_FALSE(s.converged);
  CHECK(s.termination.find("sigma") != std::string::npos);
  // Too few poses for a robust fit (8 poses: 48 equations, 42 unknowns): plain least squares, said so.
  SyntheticRigOptions few = rigOptions(4);
  few.poses = 8;
  few.noise_mm = 0;
  few.noise_rad = 0;
  const SyntheticRig small = makeSyntheticRig(g, few);
  const IdentificationSummary f = identify(g, small.calibration);
  CHECK(f.converged);
  CHECK(f.rejected.empty());
  CHECK(f.robust == RobustLoss::None);
  CHECK(f.robust_note.find("needs >= 14 poses") != std::string::npos);
  CHECK((f.delta_zeta - small.true_delta).cwiseAbs().maxCoeff() < 1e-6);
  p.model = "paper+thermal";
  CHECK(identify(g, rig.calibration, p).termination.find("unknown error model") != std::string::npos);
}

TEST_CASE("observability report: O1, weakest combinations in words, strong correlations") {
  const Geometry g = test::reference();
  SyntheticRigOptions o = rigOptions(2);
  o.poses = 20;
  const SyntheticRig rig = makeSyntheticRig(g, o);
  const IdentificationSummary s = identify(g, rig.calibration, knownNoiseOptions(RobustLoss::Huber));
  const Observability& ob = s.observability;
  CHECK(ob.O1 > 0);
  REQUIRE(ob.weakest.size() == 3);
  CHECK(ob.weakest[0].find("*") != std::string::npos);
  CHECK(ob.weakest[0].find("mm, 1 sigma") != std::string::npos);
  REQUIRE(ob.singular_values.size() == 42);
  CHECK(ob.singular_values[41] <= ob.singular_values[0]);
  for (const auto& c : ob.correlations) CHECK(std::abs(c.r) > 0.95);
  CHECK(s.FullReport().find("O1 =") != std::string::npos);
}

TEST_CASE("16 poses with one 10 mm outlier: huber rejects it, the held-out gate catches plain least squares") {
  const Geometry g = test::reference();
  int gate_failed_plain = 0;
  for (int seed = 1; seed <= 10; ++seed) {
    SyntheticRigOptions o = rigOptions(seed);
    o.poses = 16;
    o.outliers = 1;
    o.outlier_mm = 10;
    o.validation = 30;
    const SyntheticRig rig = makeSyntheticRig(g, o);
    IdentificationOptions robust, plain;
    plain.robust = RobustLoss::None;
    const IdentificationSummary s = identify(g, rig.calibration, robust);
    const HoldOutValidation v = validateHoldOut(g, s, rig.validation, robust);
    INFO("seed " << seed << ": held-out nominal " << v.table.before.mean_mm << ", identified " << v.table.after.mean_mm);
    CHECK(s.converged);
    CHECK(std::find(s.rejected.begin(), s.rejected.end(), rig.outlier_indices[0]) != s.rejected.end());
    CHECK(v.identified_not_worse);
    CHECK(v.table.after.mean_mm < 0.1 * v.table.before.mean_mm);
    const IdentificationSummary p = identify(g, rig.calibration, plain);
    gate_failed_plain += !validateHoldOut(g, p, rig.validation, plain).identified_not_worse;
  }
  CHECK(gate_failed_plain >= 1);  // 4 of these 10 seeds: the plain fit is worse than the nominal
}

TEST_CASE("measurement sigmas claimed 1/sqrt(2) too small: chi2/dof ~2 inflates the parameter covariance to the truth") {
  // Judged by the truth: over 12 seeds, RMS of (identified - true) / sigma over the 42 parameters is ~1 when
  // sigma is right; with the claimed sigmas halved in variance it is ~sqrt(2) unless the Birge ratio is applied.
  const Geometry g = test::reference();
  const std::vector<Pose> grid;  // accuracy not needed here
  double z2_right = 0, z2_small = 0, z2_small_raw = 0;
  int count = 0;
  for (int seed = 1; seed <= 12; ++seed) {
    const SyntheticRigOptions rig = rigOptions(seed);
    const IdentificationOptions right = knownNoiseOptions(RobustLoss::None);
    IdentificationOptions small = right;
    small.sigma_position_mm /= std::sqrt(2.0);
    small.sigma_orientation_rad /= std::sqrt(2.0);
    IdentificationOptions small_raw = small;
    small_raw.scale_covariance_by_chi2 = false;
    const auto a = calibrateSynthetic(g, rig, right, grid);
    const auto b = calibrateSynthetic(g, rig, small, grid);
    const auto c = calibrateSynthetic(g, rig, small_raw, grid);
    REQUIRE(a.summary.has_std_dev);
    REQUIRE(b.summary.has_std_dev);
    INFO("seed " << seed << ": chi2/dof " << a.summary.model_check.chi2_per_dof << " / "
                 << b.summary.model_check.chi2_per_dof);
    CHECK(a.summary.covariance_scale <= 1.3);  // dof 390: chi2/dof has sigma 0.07
    CHECK(b.summary.covariance_scale == Approx(b.summary.model_check.chi2_per_dof));
    CHECK(b.summary.covariance_scale > 1.6);
    CHECK(c.summary.covariance_scale == 1.0);
    // The estimate does not change, only its covariance.
    CHECK((b.summary.delta_zeta - c.summary.delta_zeta).cwiseAbs().maxCoeff() < 1e-12);
    CHECK((b.summary.std_dev.array() / c.summary.std_dev.array() - std::sqrt(b.summary.covariance_scale))
              .abs().maxCoeff() < 1e-6);
    for (int k = 0; k < kParams; ++k) {
      const double e = a.summary.delta_zeta[k] - a.rig.true_delta[k];
      z2_right += std::pow(e / a.summary.std_dev[k], 2);
      z2_small += std::pow(e / b.summary.std_dev[k], 2);
      z2_small_raw += std::pow(e / c.summary.std_dev[k], 2);
      ++count;
    }
  }
  const double rms_right = std::sqrt(z2_right / count), rms_small = std::sqrt(z2_small / count),
               rms_raw = std::sqrt(z2_small_raw / count);
  INFO("RMS error / sigma: right " << rms_right << ", claimed small and inflated " << rms_small << ", claimed small "
                                   << rms_raw);
  CHECK(rms_right == Approx(1.0).margin(0.15));
  CHECK(rms_small == Approx(1.0).margin(0.15));
  CHECK(rms_raw > 1.25);
}

TEST_CASE("Birge ratio with a prior: the data rows inflated, the prior's rows kept, never wider than the prior") {
  const Geometry g = test::reference();
  SyntheticRigOptions rig = rigOptions(3);
  rig.poses = 20;
  IdentificationOptions o = knownNoiseOptions(RobustLoss::None);
  o.prior_sigma_mm = 1.5;
  o.sigma_position_mm /= 2;  // variance claimed 4x too small
  o.sigma_orientation_rad /= 2;
  IdentificationOptions raw = o;
  raw.scale_covariance_by_chi2 = false;
  const auto b = calibrateSynthetic(g, rig, o, {});
  const auto c = calibrateSynthetic(g, rig, raw, {});
  REQUIRE(b.summary.has_std_dev);
  INFO("chi2/dof " << b.summary.model_check.chi2_per_dof);
  CHECK(b.summary.covariance_scale > 2.5);
  const Eigen::ArrayXd ratio = b.summary.std_dev.array() / c.summary.std_dev.array();
  // Each parameter between "unchanged" (set by the prior) and sqrt(s) (set by the data).
  CHECK((ratio >= 1 - 1e-9).all());
  CHECK((ratio <= std::sqrt(b.summary.covariance_scale) + 1e-9).all());
  CHECK(ratio.maxCoeff() > 0.9 * std::sqrt(b.summary.covariance_scale));  // the well-measured ones
  CHECK((b.summary.std_dev.array() <= 1.5 + 1e-9).all());
}
