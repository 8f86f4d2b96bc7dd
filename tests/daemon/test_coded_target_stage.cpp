// The daemon's coded-target stage on rendered pairs of the [V2] reference rig:
// bb_T_ee measured online from the first frames, then poses against ground truth.
#include "daemon/coded_target_stage.hpp"

#include "rendered_source.hpp"

#include <catch2/catch.hpp>

using namespace stewart;
using namespace stewart::daemon;
using namespace stewart::vision::test;

TEST_CASE("coded-target stage: bb_T_ee online, then poses within the rendered-rig accuracy") {
  const ReferenceScene s = makeReferenceScene("reference_layout.yaml");
  CodedTargetStageConfig cfg;
  cfg.bb_T_ee_frames = 5;
  CodedTargetStage stage(s.rig, s.layout, cfg);
  Measurement out;
  cv::Mat l, r;
  for (int k = 0; k < 5; ++k) {
    renderPair(s, s.home, {}, 100 + k, l, r);
    stage.measure({&l, &r, k}, out);
    INFO(out.reason);
    CHECK(out.status == MeasureStatus::Ok);  // through {bb} directly until bb_T_ee is known
  }
  REQUIRE(stage.haveBbTee());
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  double worst_mm = 0, worst_deg = 0;
  for (int k = 0; k < 8; ++k) {
    Pose p = s.home;
    for (int c = 0; c < 3; ++c) p.t[c] += 25 * u(rng);
    for (int c = 0; c < 3; ++c) p.angles[c] += deg2rad(4) * u(rng);
    renderPair(s, p, {}, 200 + k, l, r);
    stage.measure({&l, &r, 1000 + k}, out);
    INFO(out.reason);
    REQUIRE(out.status == MeasureStatus::Ok);
    const Vec6 d = poseDifference(out.pose, p);
    worst_mm = std::max(worst_mm, d.head<3>().norm());
    worst_deg = std::max(worst_deg, rad2deg(d.tail<3>().norm()));
    CHECK(out.n_targets == 12);
    CHECK(out.covariance(0, 0) > 0);
    CHECK(out.detections[0].size() == 12);
  }
  INFO("worst " << worst_mm << " mm, " << worst_deg << " deg");
  CHECK(worst_mm < 0.08);
  CHECK(worst_deg < 0.01);

  // One {aa} target hidden: still a pose; all of {aa} hidden: a reason, no pose.
  renderPair(s, s.home, {17}, 300, l, r);
  stage.measure({&l, &r, 2000}, out);
  CHECK(out.status == MeasureStatus::Ok);
  renderPair(s, s.home, {15, 16, 17, 18}, 301, l, r);
  stage.measure({&l, &r, 2001}, out);
  CHECK(out.status == MeasureStatus::TooFewTargets);
  CHECK_FALSE(out.reason.empty());
  cv::Mat small(100, 100, CV_8UC1, cv::Scalar(0));
  stage.measure({&small, &small, 2002}, out);
  CHECK(out.status == MeasureStatus::InvalidInput);
}
