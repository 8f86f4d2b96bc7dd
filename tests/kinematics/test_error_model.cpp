// Error models (paper, paper+scale), actuator scale factors in IK / FK / YAML, true accuracy.
#include "kinematics/error_model.hpp"
#include "kinematics/forward_kinematics.hpp"
#include "kinematics/jacobians.hpp"
#include "kinematics/true_accuracy.hpp"
#include "test_support.hpp"

#include <catch2/catch.hpp>

#include <random>

using namespace stewart;

TEST_CASE("the paper block of the error model equals Eq. 12 (errorModel)") {
  const Geometry g = test::reference();
  ErrorModel m;
  REQUIRE(makeErrorModel("paper", m));
  CHECK(m.size() == 42);
  for (const Pose& X : test::randomPoses(g, 10, 3)) {
    Mat6x42 G0;
    REQUIRE(errorModel(g, X, g.r_a(), G0));
    Eigen::MatrixXd G(6, 42);
    REQUIRE(modelJacobian(m, g, X, inverseKinematics(g, X).q, g.r_a(), G));
    CHECK((G - G0).cwiseAbs().maxCoeff() < 1e-12);
  }
}

TEST_CASE("leg scale columns are the derivative of the FK pose with respect to k_i (finite differences)") {
  Geometry g = test::reference();
  g.k = {0.001, -0.002, 0.0005, 0, 0.002, -0.001};
  ErrorModel m;
  REQUIRE(makeErrorModel("paper+scale", m));
  REQUIRE(m.size() == 48);
  CHECK(m.parameterName(42) == "k1");
  CHECK_FALSE(m.isLength(47));
  for (const Pose& X : test::randomPoses(g, 5, 9)) {
    const LegVector q = inverseKinematics(g, X).q;
    Eigen::MatrixXd G(6, 48);
    REQUIRE(modelJacobian(m, g, X, q, 1.0, G));  // dimensional: δX (mm, rad) per unit parameter
    for (int i = 0; i < kLegs; ++i) {
      const double h = 1e-6;
      Geometry gp = g, gm = g;
      gp.k[i] += h;
      gm.k[i] -= h;
      const Vec6 d = poseDifference(forwardKinematics(gp, q, X).pose, forwardKinematics(gm, q, X).pose) / (2 * h);
      CHECK((G.col(42 + i) - d).cwiseAbs().maxCoeff() < 1e-5 * std::max(1.0, d.cwiseAbs().maxCoeff()));
    }
  }
  const Eigen::VectorXd p = m.parameters(g);
  CHECK(p[43] == -0.002);
  CHECK(m.withParameters(test::reference(), p).k[4] == 0.002);
}

TEST_CASE("actuator scale factors: leg length S + q(1 + k) in IK and FK, kept by the YAML") {
  Geometry g = test::reference();
  g.k = {0.002, -0.002, 0.001, -0.001, 0.0, 0.003};
  CHECK(g.hasActuatorScale());
  const Pose X{g.home.t + Vec3(10, -20, 15), g.home.angles + Vec3(0.05, -0.03, 0.1)};
  const IkResult ik = inverseKinematics(g, X);
  for (int i = 0; i < kLegs; ++i) CHECK(g.legLength(i, ik.q[i]) == Approx(ik.length[i]).epsilon(1e-14));
  const IkResult ik0 = inverseKinematics(test::reference(), X);
  CHECK(ik.q[0] == Approx(ik0.q[0] / 1.002));
  const FkResult fk = forwardKinematics(g, ik.q, g.home);
  REQUIRE(fk.ok());
  CHECK(poseDifference(fk.pose, X).cwiseAbs().maxCoeff() < 1e-9);
  const Geometry back = parseGeometry(geometryToYaml(g), "scaled.yaml");
  CHECK(back.k == g.k);
  // The nominal (all k = 0) writes no actuator_scale key: files of other tools are unchanged.
  CHECK(geometryToYaml(test::reference()).find("actuator_scale") == std::string::npos);
  CHECK_THROWS_WITH(parseGeometry(geometryToYaml(g).replace(geometryToYaml(g).find("actuator_scale: [") + 17, 5, "0.9"),
                                  "bad.yaml"),
                    Catch::Contains("actuator_scale") && Catch::Contains("bad.yaml"));
}

TEST_CASE("true accuracy: zero when the model is the truth, the commanded pose error otherwise") {
  const Geometry g = test::reference();
  const std::vector<Pose> grid = accuracyGrid(g);
  CHECK(grid.size() >= 400);
  const TrueAccuracy same = trueAccuracy(g, g, grid);
  CHECK(same.failures == 0);
  CHECK(same.stats.n == static_cast<int>(grid.size()));
  CHECK(same.stats.max_mm < 1e-9);
  // A truth whose S_1 is 1 mm longer: every commanded pose is off, by at most ~1 mm (one leg).
  Geometry t = g;
  t.S[0] += 1.0;
  const TrueAccuracy off = trueAccuracy(t, g, grid);
  CHECK(off.stats.mean_mm > 0.1);
  CHECK(off.stats.max_mm < 5.0);
  CHECK(off.stats.rms_mm >= off.stats.mean_mm);
}

TEST_CASE("predicted accuracy: the floor of a parameter covariance equals the true accuracy of geometries drawn from it") {
  const Geometry g = test::reference();
  ErrorModel m;
  REQUIRE(makeErrorModel("paper", m));
  const std::vector<Pose> grid = accuracyGrid(g);
  // A covariance with correlations: C = B·Bᵀ, B random, scaled to ~10 um per parameter.
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n01;
  Eigen::MatrixXd B(42, 42);
  for (Eigen::Index k = 0; k < B.size(); ++k) B.data()[k] = 0.01 / std::sqrt(42.0) * n01(rng);
  const Eigen::MatrixXd C = B * B.transpose();
  const PredictedAccuracy p = predictedAccuracy(m, g, C, grid, 200, 1);
  REQUIRE(p.failure.empty());
  CHECK(p.stats.n == static_cast<int>(grid.size()));
  CHECK(p.mean_mm_p10 < p.stats.mean_mm);
  CHECK(p.mean_mm_p90 > p.stats.mean_mm);
  // Monte Carlo with the full kinematics: identified = truth + δp, δp ~ N(0, C).
  double mean = 0, rms_deg = 0;
  const int draws = 40;
  Eigen::VectorXd z(42);
  for (int d = 0; d < draws; ++d) {
    for (Eigen::Index k = 0; k < 42; ++k) z[k] = n01(rng);
    const Geometry identified = m.withParameters(g, m.parameters(g) + B * z);
    const TrueAccuracy a = trueAccuracy(g, identified, grid);
    mean += a.stats.mean_mm / draws;
    rms_deg += a.stats.rms_deg / draws;
  }
  INFO("predicted " << p.stats.mean_mm << " mm, drawn geometries " << mean << " mm");
  CHECK(p.stats.mean_mm == Approx(mean).epsilon(0.15));
  CHECK(p.stats.rms_deg == Approx(rms_deg).epsilon(0.15));
  // Wrong sizes and indefinite matrices are refused with the reason.
  CHECK_FALSE(predictedAccuracy(m, g, Eigen::MatrixXd::Identity(48, 48), grid).failure.empty());
  CHECK_FALSE(predictedAccuracy(m, g, -C - Eigen::MatrixXd::Identity(42, 42), grid).failure.empty());
}

TEST_CASE("predicted accuracy with a frame covariance: equals geometries whose base frame is drawn from it") {
  // A measurement whose {B} is off by exp(ξ) makes an identification find B_i' = exp(ξ)·B_i (the same rig seen
  // from the wrong frame); commanding X through that geometry reaches exp(−ξ)·X. Checked through the full
  // kinematics, and against the closed form of a translation-only error: mean |N(0, σ²I₃)| = σ·sqrt(8/π).
  const Geometry g = test::reference();
  ErrorModel m;
  REQUIRE(makeErrorModel("paper", m));
  const std::vector<Pose> grid = accuracyGrid(g);
  const Eigen::MatrixXd zero = Eigen::MatrixXd::Zero(42, 42);
  Mat6 translation = Mat6::Zero();
  translation.topLeftCorner<3, 3>() = Mat3::Identity() * 1e-6;  // 1 um per axis
  const PredictedAccuracy t = predictedAccuracy(m, g, zero, grid, 400, 1, &translation);
  REQUIRE(t.failure.empty());
  CHECK(t.stats.mean_mm == Approx(1e-3 * std::sqrt(8.0 / M_PI)).epsilon(0.08));
  CHECK(t.stats.mean_deg < 1e-12);
  Mat6 F = Mat6::Zero();  // translation 2 um, rotation 5 urad per axis, some correlation
  F.topLeftCorner<3, 3>() = Mat3::Identity() * 4e-6;
  F.bottomRightCorner<3, 3>() = Mat3::Identity() * 25e-12;
  F(0, 4) = F(4, 0) = 0.5 * 2e-3 * 5e-6;
  const PredictedAccuracy p = predictedAccuracy(m, g, zero, grid, 200, 1, &F);
  REQUIRE(p.failure.empty());
  const Eigen::LLT<Mat6> llt(F);
  std::mt19937_64 rng(9);
  std::normal_distribution<double> n01;
  double mean = 0, mean_deg = 0;
  const int draws = 60;
  for (int d = 0; d < draws; ++d) {
    Vec6 z;
    for (int k = 0; k < 6; ++k) z[k] = n01(rng);
    const Vec6 xi = llt.matrixL() * z;
    Eigen::Isometry3d E = Eigen::Isometry3d::Identity();
    E.linear() = Eigen::AngleAxisd(xi.tail<3>().norm(), xi.tail<3>().normalized()).toRotationMatrix();
    E.translation() = xi.head<3>();
    Geometry seen = g;
    for (auto& b : seen.B) b = E * b;
    const TrueAccuracy a = trueAccuracy(g, seen, grid);
    mean += a.stats.mean_mm / draws;
    mean_deg += a.stats.mean_deg / draws;
  }
  INFO("predicted " << p.stats.mean_mm << " mm / " << p.stats.mean_deg << " deg, drawn frames " << mean << " / "
                    << mean_deg);
  CHECK(p.stats.mean_mm == Approx(mean).epsilon(0.15));
  CHECK(p.stats.mean_deg == Approx(mean_deg).epsilon(0.15));
  CHECK(p.stats.mean_mm > 1.2 * t.stats.mean_mm * 2);  // the rotation adds to the 2 um translation
  Mat6 bad = -Mat6::Identity();
  CHECK_FALSE(predictedAccuracy(m, g, zero, grid, 10, 1, &bad).failure.empty());
}
