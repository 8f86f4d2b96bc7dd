// The daemon's coded-target stage on rendered pairs of the [V2] reference rig:
// bb_T_ee measured online from the first frames, then poses against ground truth.
#include "daemon/coded_target_stage.hpp"

#include "rendered_source.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <memory>
#include <set>

using namespace stewart;
using namespace stewart::daemon;
using namespace stewart::vision::test;

namespace {

std::shared_ptr<const vision::StereoPoseModel> modelOf(const ReferenceScene& s, const vision::StereoPoseOptions& o) {
  return std::make_shared<const vision::StereoPoseModel>(vision::makeStereoPoseModel(s.rig, s.layout, o));
}

}  // namespace

TEST_CASE("coded-target stage: bb_T_ee online, then poses within the rendered-rig accuracy") {
  const ReferenceScene s = makeReferenceScene("reference_layout.yaml");
  vision::StereoPoseOptions cfg;
  cfg.bb_T_ee_frames = 5;
  CodedTargetStage stage(modelOf(s, cfg));
  Measurement out;
  cv::Mat l, r;
  for (int k = 0; k < 5; ++k) {
    renderPair(s, s.home, {}, 100 + k, l, r);
    stage.measure({&l, &r, k}, out);
    INFO(out.reason);
    CHECK(out.status == MeasureStatus::PoseFailed);  // no pose until bb_T_ee is known (one chain, via {ee})
    CHECK(out.reason.find("bb_T_ee (Eq. 15) being measured: " + std::to_string(k + 1) + " of 5") != std::string::npos);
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
  vision::StereoPoseOptions cfg;
  cfg.bb_T_ee_frames = 4;
  cv::Mat l, r;
  Measurement first, again;
  const std::set<int> no_bb = {53, 54, 55, 56};  // the platform in front of the base targets
  Pose p = s.home;
  p.t[0] += 12;
  p.angles[2] += deg2rad(2);
  {
    CodedTargetStage stage(modelOf(s, cfg), true, kept);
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
  // The daemon restarts: without the session's file, no pose at all (bb_T_ee would be measured again, and
  // {bb} is hidden).
  CodedTargetStage cold(modelOf(s, {}));
  cold.measure({&l, &r, 11}, again);
  CHECK(again.status == MeasureStatus::PoseFailed);
  CHECK(again.reason.find("being measured: 0 of 20") != std::string::npos);
  // With it (what makeStageFactory does on --resume): the very same pose, bit for bit.
  vision::StereoPoseOptions resumed;
  resumed.bb_T_ee_path = kept;
  CodedTargetStage warm(modelOf(s, resumed));
  CHECK(warm.haveBbTee());
  warm.measure({&l, &r, 11}, again);
  INFO(again.reason);
  REQUIRE(again.status == MeasureStatus::Ok);
  CHECK((again.pose.t.array() == first.pose.t.array()).all());
  CHECK((again.pose.angles.array() == first.pose.angles.array()).all());
  CHECK((again.covariance.array() == first.covariance.array()).all());
}

// [V3] item 4: tracking in the daemon — vpDot2 follows the targets between full detections every K pairs.
// The same rendered sequence through a full-detection stage and a tracking stage: the tracked poses are as close
// to the truth as the fully detected ones (their difference is below the measurement's own noise); a jump that
// loses the targets gets a full detection of that very pair.
TEST_CASE("coded-target stage with tracking: poses of full detection within the noise, a loss re-detects at once",
          "[daemon][V3]") {
  const ReferenceScene s = makeReferenceScene("reference_layout.yaml");
  vision::StereoPoseOptions full_cfg;
  full_cfg.bb_T_ee_frames = 3;
  vision::StereoPoseOptions track_cfg = full_cfg;
  track_cfg.tracking_redetect_every = 8;
  CodedTargetStage full(modelOf(s, full_cfg)), tracked(modelOf(s, track_cfg));
  CHECK(tracked.stateful());
  Measurement a, b;
  cv::Mat l, r;
  int followed = 0, full_detections = 0, lost = 0, n = 0;
  double diff_sq = 0, full_sq = 0, track_sq = 0;  // mm²: tracked − full, full − truth, tracked − truth
  auto step = [&](const Pose& p, std::uint64_t seed) {
    renderPair(s, p, {}, seed, l, r);
    const bool warm = full.haveBbTee();  // no pose from the pairs that measure bb_T_ee
    full.measure({&l, &r, static_cast<std::int64_t>(seed)}, a);
    tracked.measure({&l, &r, static_cast<std::int64_t>(seed)}, b);
    INFO(a.reason << " / " << b.reason);
    const MeasureStatus expected = warm ? MeasureStatus::Ok : MeasureStatus::PoseFailed;
    REQUIRE(a.status == expected);
    REQUIRE(b.status == expected);
    CHECK(b.n_targets == a.n_targets);
    followed += b.counts.tracked;
    full_detections += b.counts.full_detections;
    lost += b.counts.track_lost;
    if (!warm) return;
    diff_sq += (b.pose.t - a.pose.t).squaredNorm();
    full_sq += poseDifference(a.pose, p).head<3>().squaredNorm();
    track_sq += poseDifference(b.pose, p).head<3>().squaredNorm();
    ++n;
  };
  for (int k = 0; k < 3; ++k) step(s.home, 600 + k);  // bb_T_ee, then the chain through {ee}
  REQUIRE(full.haveBbTee());
  REQUIRE(tracked.haveBbTee());
  Pose p = s.home;
  for (int k = 0; k < 20; ++k) {  // a slow move: 0.3 mm and 0.05 deg per pair
    p.t[0] += 0.3;
    p.t[2] += 0.1;
    p.angles[2] += deg2rad(0.05);
    step(p, 700 + k);
  }
  const int lost_before_jump = lost, full_before_jump = full_detections;
  p.t[0] += 15;  // a jump: the platform's targets leave their vpDot2 windows
  p.t[1] -= 10;
  step(p, 800);
  CHECK(lost > lost_before_jump);
  CHECK(full_detections > full_before_jump);  // this very pair, not K pairs later
  p.t[1] += 0.3;
  step(p, 801);
  const double diff_um = 1000 * std::sqrt(diff_sq / n), full_um = 1000 * std::sqrt(full_sq / n),
               track_um = 1000 * std::sqrt(track_sq / n);
  INFO("tracked " << followed << " targets, " << full_detections << " full detections, " << lost << " lost; over "
                  << n << " pairs RMS tracked-full " << diff_um << " um, full-truth " << full_um
                  << " um, tracked-truth " << track_um << " um");
  CHECK(followed > 15 * 2 * 12);  // most pairs tracked (2 cameras, more than 12 targets each)
  CHECK(full_detections < 2 * 10);
  CHECK(track_um < 1.25 * full_um);  // as accurate as full detection (measured 6.41 vs 6.43 um)
  CHECK(diff_um < 1.5 * full_um);    // and their difference of the size of the noise (measured 6.06 um)
  WARN("tracking over " << n << " pairs: RMS tracked-full " << diff_um << " um, full-truth " << full_um
                        << " um, tracked-truth " << track_um << " um; " << full_detections << " full detections of "
                        << 2 * 25 << " images");
}

// The stage is vision's "stereo pair → pose" unit behind MeasurementStage: the same pairs through both (the
// stage detecting the right camera on its own thread) give the very same poses, covariances, targets and reasons,
// through the online bb_T_ee and after it.
TEST_CASE("coded-target stage: bit for bit the poses of the stereo-pose unit, through the bb_T_ee warm-up",
          "[daemon]") {
  const ReferenceScene s = makeReferenceScene("reference_layout.yaml");
  vision::StereoPoseOptions o;
  o.bb_T_ee_frames = 3;
  const auto model = modelOf(s, o);
  CodedTargetStage stage(model, true);
  vision::StereoPoseData unit(*model);
  const std::set<int> no_bb = {53, 54, 55, 56};
  Measurement out;
  cv::Mat l, r;
  int poses = 0;
  for (int k = 0; k < 8; ++k) {
    Pose p = s.home;
    p.t[0] += 2.5 * k;
    p.angles[1] += deg2rad(0.3 * k);
    renderPair(s, p, k == 0 || k > 4 ? no_bb : std::set<int>{}, 900 + static_cast<std::uint64_t>(k), l, r);
    stage.measure({&l, &r, k}, out);
    const vision::StereoPoseResult& u = vision::measureStereoPose(*model, unit, l, r);
    INFO("pair " << k << ": " << out.reason);
    CHECK((out.status == MeasureStatus::Ok) == u.ok());
    CHECK(out.reason == u.reason);
    CHECK(out.n_targets == static_cast<int>(u.target_ids.size()));
    CHECK(std::equal(u.target_ids.begin(), u.target_ids.end(), out.target_ids.begin()));
    CHECK(out.detections[0].size() == u.detections[0].size());
    CHECK(out.detections[1].size() == u.detections[1].size());
    CHECK(out.counts.full_detections == 2);
    CHECK(stage.haveBbTee() == vision::haveBbTee(*model, unit));
    if (!u.ok()) continue;
    ++poses;
    CHECK((out.pose.t.array() == u.measurement.pose.t.array()).all());
    CHECK((out.pose.angles.array() == u.measurement.pose.angles.array()).all());
    CHECK((out.covariance.array() == u.measurement.covariance.array()).all());
    CHECK(out.rms_residual_mm == u.measurement.aa.rms_mm);
  }
  CHECK(poses == 4);  // after bb_T_ee: pair 0 ({bb} hidden) does not count, pairs 1-3 measure it, no pose before
  CHECK(stage.haveBbTee());
}
