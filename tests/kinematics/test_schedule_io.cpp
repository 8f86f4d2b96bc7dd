#include "common/config_error.hpp"
#include "kinematics/schedule_io.hpp"
#include "common/yaml_util.hpp"

#include <catch2/catch.hpp>

using namespace stewart;

TEST_CASE("schedule YAML round trip") {
  Schedule s;
  s.platform = "reference";
  s.calibration.push_back(Pose{Vec3(1, 2, 520), Vec3(0.1, -0.2, 0.05)});
  s.calibration.push_back(Pose{Vec3(-1, 2, 510), Vec3(0, 0, 0)});
  s.validation.push_back(Pose{Vec3(3, 3, 500), Vec3(0.01, 0, 0)});
  const Schedule b = parseSchedule(scheduleToYaml(s), "s.yaml");
  CHECK(b.platform == "reference");
  REQUIRE(b.calibration.size() == 2);
  REQUIRE(b.validation.size() == 1);
  CHECK((b.calibration[0].angles - s.calibration[0].angles).norm() < 1e-11);
  CHECK(scheduleToCsv(s).find("2,validation,3,3,500") != std::string::npos);
}

TEST_CASE("schedule errors are precise") {
  try {
    parseSchedule("platform: x\ncalibration_poses:\n  - [1, 2, 3, 4, 5, 6]\n  - [1, 2, 3]\n", "s.yaml");
    FAIL("no error");
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    CHECK(m.find("s.yaml:4") != std::string::npos);
    CHECK(m.find("calibration_poses[1]") != std::string::npos);
  }
  CHECK_THROWS_AS(parseSchedule("platform: x\n", "s.yaml"), ConfigError);
}

TEST_CASE("schedule YAML: unknown and duplicate keys are warned with file:line ([R1] item 9)", "[schedule][yaml]") {
  Schedule s;
  s.platform = "reference";
  s.calibration.push_back(Pose{Vec3(1, 2, 520), Vec3(0.1, -0.2, 0.05)});
  const std::string base = scheduleToYaml(s);
  {
    yaml::WarningCollector w;
    parseSchedule(base, "s.yaml");
    CHECK(w.messages().empty());  // pose_format: is known
  }
  yaml::WarningCollector w;
  const Schedule b = parseSchedule("platform: first\n" + base + "validation_pose:\n  - [0, 0, 520, 0, 0, 0]\n", "s.yaml");
  INFO(w.text());
  REQUIRE(w.messages().size() == 2);
  CHECK(w.messages()[0].find("s.yaml:") == 0);
  CHECK(w.messages()[0].find(": platform: given twice (also at line 1); the one at line 1 is used") != std::string::npos);
  CHECK(w.messages()[1].find(": validation_pose: unknown key, ignored") != std::string::npos);
  CHECK(b.platform == "first");
  CHECK(b.validation.empty());
}
