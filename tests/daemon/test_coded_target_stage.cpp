// The daemon's coded-target stage on rendered pairs of the [V2] reference rig:
// bb_T_ee measured online from the first frames, then poses against ground truth.
#include "daemon/coded_target_stage.hpp"

#include "rendered_source.hpp"

#include <catch2/catch.hpp>

#include <filesystem>
#include <set>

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

// [R1] defect 2: bb_T_ee averaged during the initial survey was not in the session, so after a
// restart every pose failed "reference cluster not measured" (the platform hides {bb}) and every
// remaining pose was skipped. Measured online, it is now kept in the session and read back on --resume.
TEST_CASE("coded-target stage: the online bb_T_ee is kept in the session and a resumed stage measures at once",
          "[daemon][R1]") {
  namespace fs = std::filesystem;
  const ReferenceScene s = makeReferenceScene("reference_layout.yaml");
  const fs::path dir = fs::temp_directory_path() / "stewart-test-stage-session";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string kept = (dir / "bb_T_ee.yaml").string();
  CodedTargetStageConfig cfg;
  cfg.bb_T_ee_frames = 4;
  cfg.bb_T_ee_save_path = kept;
  cv::Mat l, r;
  Measurement first, again;
  const std::set<int> no_bb = {53, 54, 55, 56};  // the platform in front of the base targets
  Pose p = s.home;
  p.t[0] += 12;
  p.angles[2] += deg2rad(2);
  {
    CodedTargetStage stage(s.rig, s.layout, cfg);
    for (int k = 0; k < 4; ++k) {
      renderPair(s, s.home, {}, 400 + k, l, r);
      stage.measure({&l, &r, k}, first);
    }
    REQUIRE(stage.haveBbTee());
    REQUIRE(fs::exists(kept));
    renderPair(s, p, no_bb, 500, l, r);
    stage.measure({&l, &r, 10}, first);
    REQUIRE(first.status == MeasureStatus::Ok);
  }
  // The daemon restarts: without the session's file, {bb} hidden means no pose at all.
  CodedTargetStageConfig fresh;
  CodedTargetStage cold(s.rig, s.layout, fresh);
  cold.measure({&l, &r, 11}, again);
  CHECK(again.status == MeasureStatus::TooFewTargets);
  // With it (what makeStageFactory does on --resume): the very same pose, bit for bit.
  CodedTargetStageConfig resumed;
  resumed.bb_T_ee_path = kept;
  CodedTargetStage warm(s.rig, s.layout, resumed);
  CHECK(warm.haveBbTee());
  warm.measure({&l, &r, 11}, again);
  INFO(again.reason);
  REQUIRE(again.status == MeasureStatus::Ok);
  CHECK((again.pose.t.array() == first.pose.t.array()).all());
  CHECK((again.pose.angles.array() == first.pose.angles.array()).all());
  CHECK((again.covariance.array() == first.covariance.array()).all());
}
