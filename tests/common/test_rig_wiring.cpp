// common/rig_wiring: the one reader of the parts of rig.yaml that stewart-calibd and stewart-sim share.
#include "common/rig_wiring.hpp"

#include "common/config_error.hpp"

#include <catch2/catch.hpp>

using namespace stewart;

namespace {

std::string errorOf(const std::string& text) {
  try {
    readRigWiring(yaml::loadString(text, "rig.yaml"));
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("rig wiring: the defaults when rig.yaml names none of its keys") {
  const RigWiring w = readRigWiring(yaml::loadString("platform: p.yaml\n", "rig.yaml"));
  CHECK(w.lcm_url == kDefaultLcmUrl);
  CHECK(w.lcm_url.find("ttl=0") != std::string::npos);
  CHECK_FALSE(w.legs_lcm_url.has_value());
  CHECK(w.input_mode == InputMode::ImagesT);
  CHECK(w.channels.stereo == "STEWART_STEREO");
  CHECK(w.channels.legs == "STEWART_LEGS");
  CHECK(w.channels.pose_request == "STEWART_POSE_REQUEST");
}

TEST_CASE("rig wiring: URLs, every channel and the input layout are read") {
  const RigWiring w = readRigWiring(yaml::loadString(
      "lcm_url: memq://\n"
      "lcm_url_legs: udpm://239.255.76.67:7668?ttl=0\n"
      "input: {mode: image_pair, pair_tolerance_us: 100}\n"
      "channels: {stereo: S, left: L, right: R, legs: G, pose: P, detections: D, status: T,\n"
      "           pose_request: Q, schedule_status: U, params: K, command: C}\n",
      "rig.yaml"));
  CHECK(w.lcm_url == "memq://");
  REQUIRE(w.legs_lcm_url.has_value());
  CHECK(*w.legs_lcm_url == "udpm://239.255.76.67:7668?ttl=0");
  CHECK(w.input_mode == InputMode::ImagePair);
  const Channels& c = w.channels;
  CHECK((c.stereo + c.left + c.right + c.legs + c.pose + c.detections + c.status + c.pose_request +
         c.schedule_status + c.params + c.command) == "SLRGPDTQUKC");
}

TEST_CASE("rig wiring: a wrong value is refused with file:line and the key") {
  const std::string mode = errorOf("platform: p.yaml\ninput:\n  mode: images\n");
  CHECK(mode.find("rig.yaml:3") != std::string::npos);
  CHECK(mode.find("input.mode") != std::string::npos);
  CHECK(mode.find("image_pair") != std::string::npos);
  const std::string legs = errorOf("lcm_url: memq://\nlcm_url_legs: memq://\n");
  CHECK(legs.find("rig.yaml:2") != std::string::npos);
  CHECK(legs.find("must differ from lcm_url") != std::string::npos);
}

TEST_CASE("rig wiring: input.mode detections, and input.images for the cameras and the detect role") {
  const RigWiring d = readRigWiring(yaml::loadString("input: {mode: detections}\n", "rig.yaml"));
  CHECK(d.input_mode == InputMode::Detections);
  CHECK(d.image_layout == InputMode::ImagesT);
  const RigWiring p = readRigWiring(yaml::loadString("input: {mode: detections, images: image_pair}\n", "rig.yaml"));
  CHECK(p.image_layout == InputMode::ImagePair);
  const RigWiring i = readRigWiring(yaml::loadString("input: {mode: image_pair}\n", "rig.yaml"));
  CHECK(i.image_layout == InputMode::ImagePair);
  CHECK(errorOf("input:\n  mode: image_pair\n  images: images_t\n").find("rig.yaml:3") != std::string::npos);
  CHECK(errorOf("input:\n  mode: detections\n  images: jpeg\n").find("images_t or image_pair") != std::string::npos);
}
