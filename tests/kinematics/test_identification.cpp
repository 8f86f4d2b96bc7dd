#include "kinematics/identification.hpp"
#include "kinematics/simulation.hpp"
#include "test_support.hpp"

#include <catch2/catch.hpp>

#include <random>

using namespace stewart;

TEST_CASE("noise-free §3 simulation recovers delta_zeta to 1e-9 mm for seeds 1..20") {
  const Geometry g = test::reference();
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    SimulationOptions o;
    o.seed = seed;
    o.validation = 10;
    const SimulationReport r = simulateIdentification(g, o);
    REQUIRE(r.failure.empty());
    INFO("seed " << seed << ": " << r.summary.BriefReport());
    CHECK(r.pose_set.poses.size() == 72);
    CHECK(r.summary.converged);
    CHECK(r.max_abs_param_error_mm <= 1e-9);
    // The residual no longer changes after at most 4 iterations: the residual
    // of iteration 4 (if reached) equals the final one to round-off.
    const auto& h = r.summary.history;
    REQUIRE(h.size() >= 2);
    const std::size_t k = std::min<std::size_t>(4, h.size() - 1);
    CHECK(h[k].residual_norm <= 1e-12);
    CHECK(std::abs(h[k].residual_norm - h.back().residual_norm) <= 1e-13);
    CHECK(r.validation.after.max_mm < 1e-9);
  }
}

TEST_CASE("with measurement noise the validation error reaches the noise floor") {
  const Geometry g = test::reference();
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    SimulationOptions o;
    o.seed = seed;
    o.noise_mm = 0.015;
    o.noise_rad = deg2rad(0.005);
    const SimulationReport r = simulateIdentification(g, o);
    REQUIRE(r.failure.empty());
    INFO("seed " << seed << ": after " << r.validation.after.mean_mm << " mm, oracle " << r.oracle.mean_mm);
    CHECK(r.summary.converged);
    CHECK(r.validation.after.mean_mm / r.oracle.mean_mm <= 1.3);
    CHECK(r.validation.before.mean_mm > 10 * r.validation.after.mean_mm);
    CHECK(r.summary.has_std_dev);
  }
}

TEST_CASE("predicted parameter standard deviations match the Monte-Carlo spread") {
  const Geometry g = test::reference();
  const int runs = 40;
  Eigen::Matrix<double, kParams, Eigen::Dynamic> err(kParams, runs);
  Vec42 predicted = Vec42::Zero();
  for (int k = 0; k < runs; ++k) {
    SimulationOptions o;
    o.seed = 1000 + k;
    o.noise_mm = 0.015;
    o.noise_rad = deg2rad(0.005);
    o.validation = 0;
    const SimulationReport r = simulateIdentification(g, o);
    REQUIRE(r.summary.has_std_dev);
    err.col(k) = r.summary.delta_zeta - r.true_delta;
    predicted = r.summary.std_dev;  // the design is the same every run
  }
  const Vec42 empirical = (err.array().square().rowwise().sum() / runs).sqrt();
  const double ratio = (empirical.array() / predicted.array()).mean();
  INFO("mean empirical/predicted std ratio " << ratio);
  CHECK(ratio > 0.75);
  CHECK(ratio < 1.25);
}

TEST_CASE("the dimensionless model is better conditioned than plain mm/rad on the same poses") {
  const Geometry g = test::reference();
  const PoseSet set = gridPoseSet(g, PoseSetSpec{});
  const double c_r = conditionNumber(stackedErrorModel(g, set.poses, g.r_a()));
  const double c_d = conditionNumber(stackedErrorModel(g, set.poses, 1.0));
  INFO("cond dimensionless " << c_r << ", dimensional " << c_d);
  CHECK(c_r < c_d);
  SimulationOptions o;
  o.identification.dimensionless = false;
  o.validation = 0;
  const SimulationReport r = simulateIdentification(g, o);
  CHECK(r.summary.converged);
  CHECK(r.max_abs_param_error_mm < 1e-8);
}

TEST_CASE("identification refuses too few poses, rank deficiency and bad samples with reasons") {
  const Geometry g = test::reference();
  std::vector<Sample> few(5);
  for (auto& s : few) s.measured = g.home;
  IdentificationSummary s = identify(g, few);
  CHECK_FALSE(s.converged);
  CHECK(s.termination.find("at least 7") != std::string::npos);

  // 20 samples of the same pose: 6 independent equations, rank 6 < 42.
  std::vector<Sample> same(20);
  for (auto& x : same) x.measured = g.home;
  s = identify(g, same);
  CHECK_FALSE(s.converged);
  CHECK(s.termination.find("rank") != std::string::npos);

  // A NaN sample is excluded with its reason; the rest still identify.
  SimulationOptions o;
  o.validation = 0;
  const SimulationReport r = simulateIdentification(g, o);
  std::vector<Sample> samples;
  for (const Pose& X : r.pose_set.poses) {
    Sample x;
    x.q = inverseKinematics(g, X).q;
    x.measured = forwardKinematics(r.truth, x.q, X).pose;
    samples.push_back(x);
  }
  samples[3].q[2] = std::nan("");
  samples[9].measured.t[0] = std::numeric_limits<double>::infinity();
  s = identify(g, samples);
  CHECK(s.converged);
  CHECK(s.excluded.size() == 2);
  CHECK((s.delta_zeta - r.true_delta).cwiseAbs().maxCoeff() < 1e-9);
  CHECK(s.FullReport().find("Eq. 14") != std::string::npos);
  const std::string t3 = formatTable3(s, &r.true_delta);
  CHECK(t3.find("S6") != std::string::npos);
  CHECK(t3.find("ident-true") != std::string::npos);
}

TEST_CASE("covariance weighting uses the samples' covariances") {
  const Geometry g = test::reference();
  SimulationOptions o;
  o.noise_mm = 0.015;
  o.noise_rad = deg2rad(0.005);
  o.validation = 30;
  o.identification.weight_by_covariance = true;
  const SimulationReport r = simulateIdentification(g, o);
  CHECK(r.summary.converged);
  CHECK(r.summary.has_std_dev);
  CHECK(r.validation.after.mean_mm / r.oracle.mean_mm <= 1.3);
}

TEST_CASE("least squares in place ([R1] item 5): the same solution, singular values and V as with a copy, bit for bit",
          "[identification][limits]") {
  std::mt19937_64 rng(17);
  std::normal_distribution<double> n01;
  for (const bool deficient : {false, true}) {
    Eigen::MatrixXd A(600, 42);
    for (Eigen::Index i = 0; i < A.size(); ++i) A.data()[i] = n01(rng);
    if (deficient) A.col(41) = A.col(3) - 2 * A.col(7);  // rank 41: the truncation must agree too
    Eigen::VectorXd b(600);
    for (Eigen::Index i = 0; i < b.size(); ++i) b[i] = n01(rng);
    SvdSolve copy, in_place;
    solveLeastSquares(A, b, 1e-10, copy);
    Eigen::MatrixXd work = A;
    solveLeastSquaresInPlace(work, b, 1e-10, in_place);
    CHECK(in_place.rank == copy.rank);
    CHECK(copy.rank == (deficient ? 41 : 42));
    CHECK(in_place.x == copy.x);
    CHECK(in_place.singular_values == copy.singular_values);
    CHECK(in_place.V == copy.V);
    CHECK(in_place.condition_number == copy.condition_number);
    CHECK(work != A);  // A's storage really held the factorisation
  }
}
