// daemon/config: config/rig.yaml loads; errors name file:line:key and what to do.
#include "daemon/config.hpp"
#include "common/config_error.hpp"
#include "common/yaml_util.hpp"

#include <catch2/catch.hpp>

#include <regex>

using namespace stewart::daemon;

namespace {
const std::string kDir = std::string(STEWART_SOURCE_DIR) + "/config";
std::string rigText() { return stewart::yaml::readTextFile(kDir + "/rig.yaml"); }

std::string errorOf(const std::string& text) {
  try {
    parseDaemonConfig(text, "test.yaml", kDir);
  } catch (const stewart::ConfigError& e) {
    return e.what();
  }
  return "";
}
std::string replaced(const std::string& from, const std::string& to) {
  std::string t = rigText();
  const auto p = t.find(from);
  REQUIRE(p != std::string::npos);
  return t.replace(p, from.size(), to);
}
}  // namespace

TEST_CASE("config/rig.yaml loads with the documented defaults", "[daemon][config]") {
  const DaemonConfig c = loadDaemonConfig(kDir + "/rig.yaml");
  CHECK(c.platform.name == "reference");
  CHECK(c.lcm_url == "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304");
  CHECK(c.input_mode == InputMode::ImagesT);
  CHECK(c.width == 2048);
  CHECK(c.height == 1536);
  CHECK(c.channels.pose == "STEWART_MEASURED_POSE");
  CHECK(c.measurement.stage == "coded_targets");
  CHECK(c.camera_silent_us == 1'000'000);
}

TEST_CASE("configuration errors say file:line: key: what", "[daemon][config]") {
  const std::string e1 = errorOf(replaced("\n  mode: images_t", "\n  mode: stereo"));
  CHECK(std::regex_search(e1, std::regex(R"(^test\.yaml:\d+: input\.mode: must be images_t)")));
  const std::string e2 = errorOf(replaced("stereo_capacity: 4", "stereo_capacity: 0"));
  CHECK(std::regex_search(e2, std::regex(R"(^test\.yaml:\d+: queues\.stereo_capacity: must be an integer in \[1, 64\])")));
  const std::string e3 = errorOf(replaced("platform: platforms/reference.yaml", "platform: platforms/nope.yaml"));
  CHECK(std::regex_search(e3, std::regex(R"(^test\.yaml:\d+: platform: .*nope\.yaml does not exist)")));
  const std::string e4 = errorOf(replaced("stage: coded_targets", "stage: magic"));
  CHECK(e4.find("measurement.stage: unknown measurement stage 'magic'") != std::string::npos);
  const std::string e7 = errorOf(replaced("\nchannels:", "\nlcm_url_legs: \"udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304\"\nchannels:"));
  CHECK(std::regex_search(e7, std::regex(R"(^test\.yaml:\d+: lcm_url_legs: must differ from lcm_url)")));
  const std::string e6 = errorOf(replaced("width_px: 2048", "width_px: wide"));
  CHECK(std::regex_search(e6, std::regex(R"(^test\.yaml:\d+: input\.width_px: expected a number, got 'wide')")));
}

TEST_CASE("the coded_targets stage: its options, and the V2 files it requires", "[daemon][config]") {
  const std::string coded = rigText();
  const DaemonConfig c = parseDaemonConfig(coded, "test.yaml", kDir);
  CHECK(c.measurement.stage == "coded_targets");
  CHECK(c.measurement.coded_targets.pose.polarity == stewart::vision::targets::Polarity::Light);
  CHECK(c.measurement.coded_targets.pose.bb_T_ee_frames == 20);
  CHECK_FALSE(c.measurement.coded_targets.pose.bb_T_ee_path);
  std::string t = coded;
  t.replace(t.find("polarity: light"), 15, "polarity: dark");
  CHECK(parseDaemonConfig(t, "test.yaml", kDir).measurement.coded_targets.pose.polarity ==
        stewart::vision::targets::Polarity::Dark);
  t = coded;
  t.replace(t.find("polarity: light"), 15, "polarity: bright");
  std::string e = errorOf(t);
  CHECK(e.find("test.yaml:") != std::string::npos);
  CHECK(e.find("polarity") != std::string::npos);
  t = coded;
  t.replace(t.find("cameras/reference_stereo.yaml"), 29, "cameras/none.yaml");
  e = errorOf(t);
  CHECK(e.find("stereo_calibration") != std::string::npos);
  t = coded;
  t.replace(t.find("# bb_T_ee: bb_T_ee.yaml"), 23, "bb_T_ee: missing.yaml");
  CHECK(errorOf(t).find("does not exist") != std::string::npos);
}

// [R1] defect 9: unknown and duplicate keys were accepted silently (a typo such as `stereo_capcity`
// left the default in force without a word).
TEST_CASE("unknown and duplicate keys become start-up remarks naming file:line", "[daemon][config][R1]") {
  const DaemonConfig clean = loadDaemonConfig(kDir + "/rig.yaml");
  for (const auto& n : clean.notes) {
    INFO(n);
    CHECK(n.find("unknown key") == std::string::npos);  // the shipped file is clean
    CHECK(n.find("given twice") == std::string::npos);
  }
  const std::string typo = replaced("  stereo_capacity: 4", "  stereo_capcity: 4");
  const DaemonConfig t = parseDaemonConfig(typo, "test.yaml", kDir);
  bool found = false;
  for (const auto& n : t.notes) found = found || std::regex_search(n, std::regex(R"(^test\.yaml:\d+: queues\.stereo_capcity: unknown key)"));
  CHECK(found);
  const std::string twice = replaced("  stereo_capacity: 4", "  stereo_capacity: 4\n  stereo_capacity: 8");
  const DaemonConfig d = parseDaemonConfig(twice, "test.yaml", kDir);
  found = false;
  for (const auto& n : d.notes) found = found || std::regex_search(n, std::regex(R"(^test\.yaml:\d+: queues\.stereo_capacity: given twice \(also at line \d+\))"));
  CHECK(found);
}

TEST_CASE("safety: the envelope, the operator gate and the watchdog of config/rig.yaml ([P1])", "[daemon][config]") {
  const DaemonConfig c = loadDaemonConfig(kDir + "/rig.yaml");
  const auto& o = c.calibration.schedule;
  CHECK(o.envelope.max_distance_mm == 80);
  CHECK(o.envelope.max_rotation_rad == Approx(20 * M_PI / 180));
  CHECK(o.envelope.max_step_mm == 160);
  CHECK(o.envelope.max_step_rad == Approx(40 * M_PI / 180));
  CHECK(o.envelope.max_speed_mm_s == 50);
  CHECK(o.envelope.max_angular_speed_rad_s == Approx(30 * M_PI / 180));
  CHECK(o.envelope.home.t.isApprox(c.platform.home.t));
  CHECK_FALSE(o.confirm_each);
  CHECK(c.calibration.watchdog.legs_silent_us == 1'000'000);
  CHECK(c.calibration.watchdog.cameras_silent_us == 2'000'000);
  const DaemonConfig gated =
      parseDaemonConfig(replaced("  confirm_each: false", "  confirm_each: true"), "test.yaml", kDir);
  CHECK(gated.calibration.schedule.confirm_each);
  const DaemonConfig off = parseDaemonConfig(replaced("    legs_silent_ms: 1000", "    legs_silent_ms: 0"), "test.yaml", kDir);
  CHECK(off.calibration.watchdog.legs_silent_us == 0);
  const std::string e = errorOf(replaced("  max_step_mm: 160", "  max_step_mm: -5"));
  CHECK(std::regex_search(e, std::regex(R"(^test\.yaml:\d+: safety\.max_step_mm: a limit)")));
  // Without the section: no envelope, and a start-up note says so.
  std::string t = rigText();
  const auto a = t.find("\nsafety:");
  const auto b = t.find("\n# stewart-sim");
  REQUIRE(a != std::string::npos);
  REQUIRE(b != std::string::npos);
  t.erase(a, b - a);
  const DaemonConfig none = parseDaemonConfig(t, "test.yaml", kDir);
  CHECK_FALSE(none.calibration.schedule.envelope.limited());
  bool noted = false;
  for (const auto& n : none.notes) noted = noted || n.find("no safety envelope") != std::string::npos;
  CHECK(noted);
}
