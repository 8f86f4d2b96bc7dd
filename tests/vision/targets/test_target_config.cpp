#include "common/config_error.hpp"
#include "vision/targets/renderer.hpp"
#include "common/yaml_util.hpp"
#include "vision/targets/target_config.hpp"

#include <catch2/catch.hpp>
#include <opencv2/aruco.hpp>

using namespace stewart::vision::targets;
using stewart::ConfigError;
using stewart::vision::TargetFamily;

namespace {
TargetConfig load(const std::string& text) {
  return loadTargetConfig(stewart::yaml::loadString(text, "rig.yaml").child("targets"));
}
}  // namespace

TEST_CASE("target configuration selects the family and the ring options") {
  const TargetConfig d = load("targets: {}\n");
  CHECK(d.family == TargetFamily::RingCodeSchneider);
  CHECK(d.ring.bits == 14);
  const TargetConfig c = load("targets:\n  scheme: cctdecode\n  bits: 12\n  polarity: dark\n  redetect_every: 5\n"
                              "  correct_perspective: false\n");
  CHECK(c.family == TargetFamily::RingCodeCctDecode);
  CHECK(c.ring.bits == 12);
  CHECK(c.ring.polarity == Polarity::Dark);
  CHECK(c.trackerOptions().redetect_every == 5);
  CHECK_FALSE(c.ring.correct_perspective);
  CHECK(load("targets:\n  family: apriltag36h11\n  apriltag: {quad_decimate: 2}\n").family == TargetFamily::AprilTag36h11);
}

TEST_CASE("target configuration errors name file, line and key") {
  auto msg = [](const std::string& text) {
    try {
      load(text);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  CHECK_THAT(msg("targets:\n  bits: 13\n"), Catch::Contains("rig.yaml:2:") && Catch::Contains("targets.bits") &&
                                               Catch::Contains("use 8, 10, 12, 14 or 16"));
  CHECK_THAT(msg("targets:\n  family: qr\n"), Catch::Contains("targets.family") && Catch::Contains("apriltag36h11"));
  CHECK_THAT(msg("targets:\n  polarity: grey\n"), Catch::Contains("auto, light or dark"));
  CHECK_THAT(msg("targets:\n  correct_perspective: maybe\n"), Catch::Contains("true or false"));
}

TEST_CASE("the family detector delivers the configured family") {
  const RingCodebook book(14, RingScheme::Schneider);
  cv::Mat canvas = makeCanvas({200, 200}, 30.0);
  Eigen::Matrix3d H = Eigen::Matrix3d::Identity();
  H(0, 0) = H(1, 1) = 8;
  H(0, 2) = H(1, 2) = 100;
  paintRingTarget(canvas, ringTarget(book, 56, 1.0), H, 220.0, 4);
  const cv::Mat ring_img = finishImage(canvas, {0.8, 2.0, 1});
  FamilyDetector ring(load("targets: {family: ring}\n"));
  REQUIRE(ring.detect(ring_img).size() == 1);
  CHECK(ring.detect(ring_img)[0].id == 56);
  FamilyDetector tags(load("targets: {family: apriltag36h11}\n"));
  CHECK(tags.detect(ring_img).empty());
  cv::Mat tag, img(200, 200, CV_8UC1, cv::Scalar(255));
  cv::aruco::drawMarker(cv::aruco::getPredefinedDictionary(cv::aruco::DICT_APRILTAG_36h11), 17, 120, tag, 1);
  tag.copyTo(img(cv::Rect(40, 40, 120, 120)));
  const auto& ds = tags.detect(img);
  REQUIRE(ds.size() == 1);
  CHECK(ds[0].id == 17);
  CHECK(ds[0].family == TargetFamily::AprilTag36h11);
  // unblurred, pixel-aligned edges: AprilTag's quad fit is good to about 0.1–0.2 px here
  CHECK(ds[0].centre.x() == Approx(99.5).margin(0.25));
  CHECK(ds[0].centre.y() == Approx(99.5).margin(0.25));
}

TEST_CASE("targets section: unknown and duplicate keys are warned with file:line ([R1] item 9)", "[targets][yaml]") {
  {
    stewart::yaml::WarningCollector w;
    load("targets:\n  bits: 12\n  polarity: dark\n");
    CHECK(w.messages().empty());
  }
  stewart::yaml::WarningCollector w;
  const TargetConfig c = load("other: 1\ntargets:\n  bits: 12\n  polarty: dark\n  bits: 14\n  apriltag: {threds: 2}\n");
  INFO(w.text());
  REQUIRE(w.messages().size() == 3);  // other: is the enclosing document's key, not the section's
  CHECK(w.messages()[0].rfind("rig.yaml:5: targets.bits: given twice (also at line 3); the one at line 3 is used", 0) == 0);
  CHECK(w.messages()[1].rfind("rig.yaml:4: targets.polarty: unknown key", 0) == 0);
  CHECK(w.messages()[2].rfind("rig.yaml:6: targets.apriltag.threds: unknown key", 0) == 0);
  CHECK(c.ring.bits == 12);
}
