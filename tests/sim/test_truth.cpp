#include "sim/truth.hpp"

#include "kinematics/config_error.hpp"
#include "kinematics/geometry_yaml.hpp"

#include <catch2/catch.hpp>

#include <cstdio>
#include <fstream>

using namespace stewart;
using namespace stewart::sim;

TEST_CASE("default truth: before-calibration error like the paper's Table 4") {
  const Geometry g = loadGeometry(std::string(STEWART_SOURCE_DIR) + "/config/platforms/reference.yaml");
  ErrorStats before;
  const Truth t = drawTruth(g, TruthOptions{}, &before);
  INFO("mean " << before.mean_mm << " mm, max " << before.max_mm << " mm, mean " << before.mean_deg << " deg");
  CHECK(before.mean_mm == Approx(2.5).margin(0.15));
  CHECK(before.max_mm < 5.0);
  CHECK((t.geometry.parameters() - g.parameters() - t.delta_zeta).cwiseAbs().maxCoeff() < 1e-12);
  const Truth same = drawTruth(g, TruthOptions{});
  CHECK(same.delta_zeta == t.delta_zeta);  // seeded
}

TEST_CASE("truth file round trip, loadable as a platform") {
  const Geometry g = loadGeometry(std::string(STEWART_SOURCE_DIR) + "/config/platforms/reference.yaml");
  TruthOptions o;
  o.error_mm = 0.5;
  Truth t = drawTruth(g, o);
  t.effects.backlash_mm = 0.01;
  t.effects.actuator_scale[4] = 0.999;
  const std::string path = "/tmp/stewart-test-truth.yaml";
  REQUIRE(saveTruth(path, t).empty());
  const Truth back = loadTruth(path, g);
  CHECK((back.delta_zeta - t.delta_zeta).cwiseAbs().maxCoeff() < 1e-12);
  CHECK(back.effects.backlash_mm == 0.01);
  CHECK(back.effects.actuator_scale[4] == 0.999);
  CHECK(loadGeometry(path).validate().empty());
  std::ofstream(path, std::ios::app) << "";
  {
    std::ofstream bad(path);
    bad << geometryToYaml(t.geometry) << "truth:\n  backlash_mm: -3\n";
  }
  CHECK_THROWS_AS(loadTruth(path, g), ConfigError);
  std::remove(path.c_str());
}
