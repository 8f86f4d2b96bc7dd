// daemon/dot_stage on rendered 2048×1536 pairs of seeded random poses: the
// measured bb_T_aa matches the rendered truth; too few targets is a reason.
#include "daemon/dot_rig.hpp"
#include "daemon/dot_stage.hpp"

#include <catch2/catch.hpp>

#include <Eigen/Eigenvalues>

#include <random>

using namespace stewart;
using namespace stewart::daemon;

TEST_CASE("the dots stage measures rendered poses", "[daemon][dots]") {
  const DaemonConfig cfg = loadDaemonConfig(std::string(STEWART_SOURCE_DIR) + "/config/rig.yaml");
  const DotRig rig = makeDotRig(cfg.measurement.dots);
  DotStage stage(cfg.measurement.dots, cfg.measurement, cfg.platform.home, cfg.width, cfg.height);
  const cv::Mat bg = makeBackground(cfg.width, cfg.height, 5);
  cv::Mat left(cfg.height, cfg.width, CV_8UC1), right(cfg.height, cfg.width, CV_8UC1);
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> dt(-15, 15), da(-1.5, 1.5);
  double worst_mm = 0, worst_deg = 0;
  Measurement m;
  for (int k = 0; k < 8; ++k) {
    Pose truth = cfg.platform.home;
    truth.t += Vec3(dt(rng), dt(rng), dt(rng));
    truth.angles += Vec3(deg2rad(da(rng)), deg2rad(da(rng)), deg2rad(da(rng)));
    renderDots(rig, 0, truth, bg, left);
    renderDots(rig, 1, truth, bg, right);
    stage.measure(StereoInput{&left, &right, k}, m);
    REQUIRE(m.status == MeasureStatus::Ok);
    CHECK(m.n_targets == 16);
    const Vec6 d = poseDifference(m.pose, truth);
    worst_mm = std::max(worst_mm, d.head<3>().cwiseAbs().maxCoeff());
    worst_deg = std::max(worst_deg, rad2deg(d.tail<3>().cwiseAbs().maxCoeff()));
    // The reported covariance is positive definite.
    CHECK(Eigen::SelfAdjointEigenSolver<Mat6>(m.covariance).eigenvalues().minCoeff() > 0);
  }
  INFO("worst position error " << worst_mm << " mm, orientation " << worst_deg << " deg");
  CHECK(worst_mm < 0.1);
  CHECK(worst_deg < 0.03);
}

TEST_CASE("an empty pair is measured as too few targets with the reason", "[daemon][dots][bad-input]") {
  const DaemonConfig cfg = loadDaemonConfig(std::string(STEWART_SOURCE_DIR) + "/config/rig.yaml");
  DotStage stage(cfg.measurement.dots, cfg.measurement, cfg.platform.home, cfg.width, cfg.height);
  const cv::Mat bg = makeBackground(cfg.width, cfg.height, 6);
  Measurement m;
  stage.measure(StereoInput{&bg, &bg, 1}, m);
  CHECK(m.status == MeasureStatus::TooFewTargets);
  CHECK(m.reason.find("need 4") != std::string::npos);
  const cv::Mat wrong(100, 100, CV_8UC1, cv::Scalar(0));
  stage.measure(StereoInput{&wrong, &wrong, 2}, m);
  CHECK(m.status == MeasureStatus::InvalidInput);
}
