// vision/stereo/stereo_pose: "stereo pair → pose" on rendered pairs of the [V2] reference rig —
// the online bb_T_ee (Eq. 15) after N pairs that see {bb} and {ee}, the image and detection
// entries against measurePose on the same detections, bad images, no allocation per pair.
#include "allocation_count.hpp"
#include "rendered_source.hpp"

#include "common/atomic_file.hpp"
#include "vision/stereo/stereo_pose.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>

using namespace stewart;
using namespace stewart::vision;
using namespace stewart::vision::test;

namespace {

const std::set<int> kBaseHidden = {53, 54, 55, 56};  // the platform in front of the base targets

Pose moved(const ReferenceScene& s, double dx_mm, double dgamma_deg) {
  Pose p = s.home;
  p.t[0] += dx_mm;
  p.t[2] -= 0.5 * dx_mm;
  p.angles[2] += deg2rad(dgamma_deg);
  return p;
}

// The model without a surveyed bb_T_ee: measured online from `frames` pairs.
StereoPoseModel onlineModel(const ReferenceScene& s, int frames) {
  StereoPoseOptions o;
  o.bb_T_ee_frames = frames;
  return makeStereoPoseModel(s.rig, s.layout, o);
}

bool same(const Pose& a, const Pose& b) {
  return (a.t.array() == b.t.array()).all() && (a.angles.array() == b.angles.array()).all();
}

}  // namespace

TEST_CASE("stereo pose: the online bb_T_ee after N pairs that see bb and ee, then the chain through ee",
          "[stereo][stereo_pose]") {
  const ReferenceScene s = makeReferenceScene("reference_layout.yaml");
  const StereoPoseModel m = onlineModel(s, 4);
  StereoPoseData d(m);
  cv::Mat l, r;

  // {bb} hidden before bb_T_ee is known: no pose, and the pair does not count.
  renderPair(s, s.home, kBaseHidden, 10, l, r);
  const StereoPoseResult& first = measureStereoPose(m, d, l, r);
  CHECK(first.measurement.status == PoseStatus::NoBbTee);
  CHECK(first.reason.find("being measured: 0 of 4") != std::string::npos);
  CHECK_FALSE(haveBbTee(m, d));
  CHECK(dependsOnEarlierPairs(m, d));

  // While bb_T_ee is averaged there is no pose at all, not one through {bb} directly: every pose of a
  // session goes through the one chain via {ee} (Eq. 16).
  std::vector<std::vector<TriangulatedPoint>> seen;  // what the warm-up should average
  for (int k = 0; k < 4; ++k) {
    renderPair(s, moved(s, 3.0 * k, 0.2 * k), {}, 20 + static_cast<std::uint64_t>(k), l, r);
    const StereoPoseResult& res = measureStereoPose(m, d, l, r);
    INFO("pair " << k << ": " << res.reason);
    CHECK_FALSE(res.ok());
    CHECK(res.measurement.status == PoseStatus::NoBbTee);
    CHECK(res.reason.find("being measured: " + std::to_string(k + 1) + " of 4") != std::string::npos);
    CHECK((res.reason.find("done") != std::string::npos) == (k == 3));
    CHECK(res.bb_T_ee_measured == (k == 3));
    CHECK(haveBbTee(m, d) == (k == 3));
    CHECK(res.target_ids.size() == 12);
    seen.push_back(d.pose.points);
  }
  REQUIRE(haveBbTee(m, d));
  CHECK_FALSE(dependsOnEarlierPairs(m, d));
  CHECK(d.bb_T_ee.frames == 4);
  const BbTee expected = measureBbTee(m.pose.bb, m.pose.ee, seen, m.pose.registration);
  CHECK((d.bb_T_ee.T.matrix().array() == expected.T.matrix().array()).all());
  CHECK((d.bb_T_ee.covariance.array() == expected.covariance.array()).all());
  // The covariance of a mean of at most covariance_frames frames (the survey's bias does not average).
  const BbTee plain = measureBbTee(m.pose.bb, m.pose.ee, seen, m.pose.registration, 0);
  const BbTee capped = measureBbTee(m.pose.bb, m.pose.ee, seen, m.pose.registration, 2);
  CHECK((capped.T.matrix().array() == plain.T.matrix().array()).all());
  CHECK((capped.covariance - 2.0 * plain.covariance).norm() <= 1e-12 * plain.covariance.norm());
  CHECK(plain.covariance.norm() > 0);
  const Eigen::Isometry3d truth = s.cam_T_bb().inverse() * s.cam_T_ee();
  CHECK((d.bb_T_ee.T.translation() - truth.translation()).norm() < 0.05);
  CHECK(Eigen::AngleAxisd(d.bb_T_ee.T.linear() * truth.linear().transpose()).angle() < deg2rad(0.01));

  // Now {bb} may be hidden: the pose goes through {ee} (Eq. 16) and is the true one.
  const Pose p = moved(s, 12, 1.5);
  renderPair(s, p, kBaseHidden, 30, l, r);
  const StereoPoseResult& later = measureStereoPose(m, d, l, r);
  INFO(later.reason);
  REQUIRE(later.ok());
  CHECK(later.measurement.ee.ok());
  CHECK_FALSE(later.bb_T_ee_measured);
  const Vec6 e = poseDifference(later.measurement.pose, p);
  CHECK(e.head<3>().norm() < 0.08);
  CHECK(rad2deg(e.tail<3>().norm()) < 0.01);
}

TEST_CASE("stereo pose: images, detections and measurePose on the same detections give the very same pose",
          "[stereo][stereo_pose]") {
  namespace fs = std::filesystem;
  const ReferenceScene s = makeReferenceScene("reference_layout.yaml");
  BbTee surveyed;  // bb_T_ee as the survey would find it: the true relative pose (Eq. 15)
  surveyed.ok = true;
  surveyed.frames = 1;
  surveyed.T = s.cam_T_bb().inverse() * s.cam_T_ee();
  const std::string file = (fs::temp_directory_path() / "stewart-test-stereo-pose-bb_T_ee.yaml").string();
  REQUIRE(writeFileAtomically(file, bbTeeToYaml(surveyed)).empty());
  StereoPoseOptions o;
  o.bb_T_ee_path = file;
  o.reference_window = 3;
  const StereoPoseModel m = makeStereoPoseModel(s.rig, s.layout, o);
  CHECK(m.pose.chain == PoseMeasurementModel::Chain::ViaEe);
  StereoPoseData from_images(m), from_detections(m);
  PoseMeasurementModel chain = nominalPoseModel(s.rig, s.layout, loadBbTee(file));
  chain.reference_window = 3;
  PoseMeasurementData chain_data;
  cv::Mat l, r;
  for (int k = 0; k < 5; ++k) {
    renderPair(s, moved(s, -4.0 * k, -0.3 * k), k == 2 ? std::set<int>{17} : std::set<int>{}, 40 + k, l, r);
    const StereoPoseResult& a = measureStereoPose(m, from_images, l, r);
    INFO("pair " << k << ": " << a.reason);
    REQUIRE(a.ok());
    CHECK(a.counts[0].full_detections == 1);
    CHECK(a.counts[1].full_detections == 1);
    CHECK(a.measurement.reference_frames == std::min(k + 1, 3));
    const StereoPoseResult& b = measureStereoPose(m, from_detections, a.detections[0], a.detections[1]);
    REQUIRE(b.ok());
    CHECK(b.counts[0].full_detections == 0);
    const PoseMeasurement c = measurePose(chain, chain_data, a.detections[0], a.detections[1]);
    REQUIRE(c.ok());
    CHECK(same(a.measurement.pose, b.measurement.pose));
    CHECK(same(a.measurement.pose, c.pose));
    CHECK((a.measurement.covariance.array() == c.covariance.array()).all());
    CHECK((a.measurement.bb_T_aa.matrix().array() == c.bb_T_aa.matrix().array()).all());
    CHECK(a.target_ids == b.target_ids);
    CHECK(a.target_ids.size() == (k == 2 ? 11u : 12u));
  }
  fs::remove(file);
}

TEST_CASE("stereo pose: images of another size are refused with the reason, and no allocation per pair after warm-up",
          "[stereo][stereo_pose]") {
  const ReferenceScene s = makeReferenceScene("reference_layout.yaml");
  const StereoPoseModel m = onlineModel(s, 2);
  StereoPoseData d(m);
  const cv::Mat small(100, 100, CV_8UC1, cv::Scalar(0));
  const StereoPoseResult& bad = measureStereoPose(m, d, small, small);
  CHECK(bad.measurement.status == PoseStatus::InvalidImages);
  CHECK(bad.reason == toString(PoseStatus::InvalidImages));
  CHECK(bad.detections[0].empty());

  std::vector<cv::Mat> left(4), right(4);
  for (std::size_t k = 0; k < 4; ++k) renderPair(s, moved(s, 2.0 * k, 0.1 * k), {}, 50 + k, left[k], right[k]);
  for (int k = 0; k < 6; ++k) {  // warm-up: bb_T_ee (no pose from its 2 pairs), the detectors' and the result's buffers
    const StereoPoseResult& w = measureStereoPose(m, d, left[k % 4], right[k % 4]);
    REQUIRE(w.ok() == (k >= 2));
  }
  REQUIRE(haveBbTee(m, d));
  const Detections dl = d.result.detections[0], dr = d.result.detections[1];
  int ok = 0;
  const long before = allocationCount();
  for (int k = 0; k < 20; ++k) ok += measureStereoPose(m, d, dl, dr).ok();
  const long detections_allocs = allocationCount() - before;
  CHECK(ok == 20);
  if (allocationsCounted()) CHECK(detections_allocs == 0);
  else WARN("allocations are not counted under AddressSanitizer");
  const long images_before = allocationCount();
  for (int k = 0; k < 8; ++k) ok += measureStereoPose(m, d, left[k % 4], right[k % 4]).ok();
  const long image_allocs = allocationCount() - images_before;
  CHECK(ok == 28);
  WARN("operator new per pair after warm-up: " << detections_allocs / 20.0 << " from detections, "
                                                << image_allocs / 8.0 << " from images (detector included)");
}
