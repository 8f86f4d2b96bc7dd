#include "sim/truth.hpp"

#include "common/config_error.hpp"
#include "kinematics/geometry_yaml.hpp"
#include "common/yaml_util.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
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
  CHECK(back.geometry.k == std::array<double, kLegs>{});  // the simulator scales the extensions itself
  CHECK(loadGeometry(path).validate().empty());
  // Any geometry reader sees the true rig's leg lengths: k_i = scale_i - 1.
  CHECK(loadGeometry(path).k[4] == Approx(0.999 - 1.0).margin(1e-15));
  CHECK(loadGeometry(path).legLength(4, 100.0) == Approx(t.geometry.S[4] + 0.999 * 100.0).epsilon(1e-15));
  std::ofstream(path, std::ios::app) << "";
  {
    std::ofstream bad(path);
    bad << geometryToYaml(t.geometry) << "truth:\n  backlash_mm: -3\n";
  }
  CHECK_THROWS_AS(loadTruth(path, g), ConfigError);
  std::remove(path.c_str());
}

TEST_CASE("truth file: unknown and duplicate keys are warned with file:line ([R1] item 9)", "[sim][yaml]") {
  const Geometry g = loadGeometry(std::string(STEWART_SOURCE_DIR) + "/config/platforms/reference.yaml");
  Truth t = drawTruth(g, TruthOptions{});
  t.effects.backlash_mm = 0.01;
  const std::string text = truthToYaml(t);
  const std::string path = "/tmp/stewart-test-truth-keys.yaml";
  std::ofstream(path) << text;
  {
    yaml::WarningCollector w;
    loadTruth(path, g);
    INFO(w.text());
    CHECK(w.messages().empty());  // what --write-truth writes (metadata:, truth.delta_zeta_mm) is clean
  }
  const auto n = static_cast<int>(std::count(text.begin(), text.end(), '\n'));
  std::ofstream(path) << text << "  backlash_mm: 0.5\n  backlash_um: 3\n";
  yaml::WarningCollector w;
  const Truth back = loadTruth(path, g);
  INFO(w.text());
  REQUIRE(w.messages().size() == 2);
  CHECK(w.messages()[0].rfind(path + ":" + std::to_string(n + 1) + ": truth.backlash_mm: given twice", 0) == 0);
  CHECK(w.messages()[0].find("is used, this one is ignored") != std::string::npos);
  CHECK(w.messages()[1].rfind(path + ":" + std::to_string(n + 2) + ": truth.backlash_um: unknown key", 0) == 0);
  CHECK(back.effects.backlash_mm == 0.01);
  std::remove(path.c_str());
}
