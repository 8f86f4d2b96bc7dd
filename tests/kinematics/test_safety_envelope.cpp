// [P1] the safety envelope: rotation angles between orientations, each limit with its reason, 0 = no
// limit, move times at the speed limits, and the `safety:` reader's errors with file:line.
#include "kinematics/safety_envelope.hpp"

#include "common/config_error.hpp"
#include "common/yaml_util.hpp"

#include <catch2/catch.hpp>

using namespace stewart;

namespace {
constexpr double kDeg = M_PI / 180.0;
}

TEST_CASE("rotationBetween is the angle of R_a^T R_b") {
  const Pose a{Vec3::Zero(), Vec3::Zero()};
  CHECK(rotationBetween(a, a) == Approx(0).margin(1e-12));
  CHECK(rotationBetween(a, Pose{Vec3::Zero(), Vec3(10 * kDeg, 0, 0)}) == Approx(10 * kDeg));
  CHECK(rotationBetween(a, Pose{Vec3::Zero(), Vec3(0, 0, -30 * kDeg)}) == Approx(30 * kDeg));
  // Two 10° rotations about orthogonal axes: more than either, less than their sum.
  const double both = rotationBetween(a, Pose{Vec3::Zero(), Vec3(10 * kDeg, 10 * kDeg, 0)});
  CHECK(both > 14 * kDeg);
  CHECK(both < 14.2 * kDeg);
  const Pose b{Vec3::Zero(), Vec3(3 * kDeg, -4 * kDeg, 5 * kDeg)};
  const Pose c{Vec3::Zero(), Vec3(-2 * kDeg, 6 * kDeg, 1 * kDeg)};
  CHECK(rotationBetween(b, c) == Approx(rotationBetween(c, b)));
}

TEST_CASE("checkEnvelope: each limit refuses with its numbers, 0 is no limit") {
  SafetyEnvelope e;
  e.home = Pose{Vec3(0, 0, 520), Vec3::Zero()};
  const Pose from = e.home;
  const Pose far{Vec3(60, 0, 520), Vec3::Zero()};
  CHECK(checkEnvelope(e, from, far).ok());  // nothing limited
  CHECK_FALSE(e.limited());
  e.max_distance_mm = 50;
  EnvelopeCheck c = checkEnvelope(e, from, far);
  CHECK(c.reason == "distance from home 60.000 mm exceeds the safety envelope's 50.000 mm");
  CHECK(c.distance_mm == Approx(60));
  e.max_distance_mm = 0;
  e.max_step_mm = 40;
  c = checkEnvelope(e, Pose{Vec3(30, 0, 520), Vec3::Zero()}, far);
  CHECK(c.ok());
  CHECK(c.step_mm == Approx(30));
  CHECK(checkEnvelope(e, from, far).reason.find("step 60.000 mm") == 0);
  e.max_rotation_rad = 5 * kDeg;
  CHECK(checkEnvelope(e, from, Pose{e.home.t, Vec3(0, 6 * kDeg, 0)}).reason.find("rotation from home 6.000 deg") == 0);
  e.max_rotation_rad = 0;
  e.max_step_rad = 2 * kDeg;
  CHECK(checkEnvelope(e, from, Pose{e.home.t, Vec3(0, 3 * kDeg, 0)}).reason.find("rotation step 3.000 deg") == 0);
  CHECK_FALSE(checkEnvelope(e, from, Pose{Vec3(NAN, 0, 0), Vec3::Zero()}).ok());
  // Move time: the slower of translation and rotation at the speed limits.
  e = SafetyEnvelope{};
  e.max_speed_mm_s = 10;
  e.max_angular_speed_rad_s = 1 * kDeg;
  c = checkEnvelope(e, from, Pose{Vec3(20, 0, 520), Vec3(0, 0, 3 * kDeg)});
  CHECK(c.ok());
  CHECK(c.move_time_s == Approx(3.0));
  CHECK(e.limited());
}

TEST_CASE("safety: section of rig.yaml, with file:line errors") {
  const Pose home{Vec3(0, 0, 520), Vec3::Zero()};
  const yaml::Ctx root = yaml::loadString(
      "safety:\n  max_distance_mm: 80\n  max_rotation_deg: 20\n  max_step_mm: 150\n  max_step_deg: 35\n"
      "  max_speed_mm_s: 25\n  max_angular_speed_deg_s: 10\n  home: {t_mm: [0, 0, 500]}\n",
      "rig.yaml");
  const SafetyEnvelope e = safetyEnvelopeFromYaml(root.child("safety"), home);
  CHECK(e.max_distance_mm == 80);
  CHECK(e.max_rotation_rad == Approx(20 * kDeg));
  CHECK(e.max_step_mm == 150);
  CHECK(e.max_step_rad == Approx(35 * kDeg));
  CHECK(e.max_speed_mm_s == 25);
  CHECK(e.max_angular_speed_rad_s == Approx(10 * kDeg));
  CHECK(e.home.t.z() == 500);
  CHECK(e.home.angles.isZero());
  const yaml::Ctx bad = yaml::loadString("safety:\n  max_step_mm: 10\n  max_distance_mm: -1\n", "rig.yaml");
  try {
    safetyEnvelopeFromYaml(bad.child("safety"), home);
    FAIL("a negative limit was accepted");
  } catch (const ConfigError& err) {
    CHECK(std::string(err.what()).find("rig.yaml:3") != std::string::npos);
    CHECK(std::string(err.what()).find("safety.max_distance_mm") != std::string::npos);
  }
}
