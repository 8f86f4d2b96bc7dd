#include "common/config_error.hpp"
#include "kinematics/geometry_yaml.hpp"
#include "test_support.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <fstream>

using namespace stewart;

namespace {
std::string yamlOf(const std::string& replace_from = "", const std::string& replace_to = "") {
  std::string s = geometryToYaml(test::reference());
  if (!replace_from.empty()) {
    const auto p = s.find(replace_from);
    REQUIRE(p != std::string::npos);
    s.replace(p, replace_from.size(), replace_to);
  }
  return s;
}
std::string geometryErrorOf(const std::string& text) {
  try {
    parseGeometry(text, "platform.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("reference platform loads and r_a is the circle through the A_i") {
  const Geometry g = test::reference();
  CHECK(g.validate().empty());
  CHECK(g.r_a() == Approx(200.0).margin(1e-5));  // file coordinates are rounded to 1e-6 mm
  CHECK(g.platformScale() == Approx(200.0).margin(1e-5));
  REQUIRE(g.limits.q_min);
  CHECK(*g.limits.q_min == -150);
}

TEST_CASE("least-squares circle on a tilted plane with noise") {
  const Mat3 R = rotationFromEuler(Vec3(0.4, -0.3, 1.0));
  const Vec3 c(10, -20, 30);
  std::vector<Vec3> p;
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0, 0.01);
  for (int k = 0; k < 12; ++k) {
    const double th = 2 * M_PI * k / 12 + 0.1;
    p.push_back(c + R * Vec3(123.0 * std::cos(th) + n(rng), 123.0 * std::sin(th) + n(rng), 0));
  }
  const CircleFit f = fitCircle3d(p.data(), static_cast<int>(p.size()));
  CHECK(f.radius == Approx(123.0).margin(0.02));
  CHECK((f.centre - c).norm() < 0.02);
  CHECK(std::abs(f.normal.dot(R.col(2))) == Approx(1.0).margin(1e-6));
}

TEST_CASE("parameter vector follows Eq. 11 and round-trips") {
  const Geometry g = test::reference();
  const Vec42 z = g.parameters();
  CHECK(z.segment<3>(0) == g.B[0]);
  CHECK(z.segment<3>(3) == g.A[0]);
  CHECK(z[6] == g.S[0]);
  CHECK(z.segment<3>(35) == g.B[5]);
  CHECK(parameterName(0) == "B1.x");
  CHECK(parameterName(11) == "A2.y");
  CHECK(parameterName(41) == "S6");
  Vec42 d = Vec42::LinSpaced(-1, 1);
  CHECK((g.perturbed(d).parameters() - z - d).cwiseAbs().maxCoeff() < 1e-12);
}

TEST_CASE("geometry YAML round trip keeps full precision") {
  Geometry g = test::reference().perturbed(Vec42::Constant(1.0 / 3.0));
  const Geometry h = parseGeometry(geometryToYaml(g, {{"source", "test"}}), "x.yaml");
  CHECK((h.parameters() - g.parameters()).cwiseAbs().maxCoeff() == 0.0);
  CHECK(h.base_axis[2].isApprox(g.base_axis[2]));
  CHECK(*h.limits.leg_diameter == *g.limits.leg_diameter);
}

TEST_CASE("broken geometry files name file, line and key") {
  std::string e = geometryErrorOf(yamlOf("initial_offsets_mm", "initial_offset"));
  CHECK(e.find("platform.yaml") != std::string::npos);
  CHECK(e.find("initial_offsets_mm") != std::string::npos);
  CHECK(e.find("missing") != std::string::npos);

  e = geometryErrorOf("name: x\nbase_joints_mm:\n  - [1, 2, 3]\n");
  CHECK(e.find("platform.yaml:3:") != std::string::npos);  // the sequence starts on line 3
  CHECK(e.find("six") != std::string::npos);

  e = geometryErrorOf("name: x\nbase_joints_mm: [[1, 2, .nan], [1, 2, 3], [1, 2, 3], [1, 2, 3], [1, 2, 3], [1, 2, 3]]\n");
  CHECK(e.find("base_joints_mm[0][2]") != std::string::npos);
  CHECK(e.find("finite") != std::string::npos);

  e = geometryErrorOf("name: [unclosed\n");
  CHECK(e.find("syntax") != std::string::npos);

  e = geometryErrorOf(yamlOf("stroke_mm: [-150, 150]", "stroke_mm: [150, -150]"));
  CHECK(e.find("limits.stroke_mm") != std::string::npos);

  e = geometryErrorOf(yamlOf("stroke_mm: [-150, 150]", "stroke_mm: [-150, abc]"));
  CHECK(e.find("limits.stroke_mm[1]") != std::string::npos);
  CHECK(e.find("abc") != std::string::npos);

  CHECK_THROWS_AS(loadGeometry("/nonexistent/platform.yaml"), ConfigError);
}

TEST_CASE("geometry validation catches degenerate platforms") {
  Geometry g = test::reference();
  g.A[1] = g.A[0];
  CHECK(g.validate().find("coincide") != std::string::npos);
  g = test::reference();
  g.S[3] = -1;
  CHECK_FALSE(g.validate().empty());
}

TEST_CASE("geometry YAML: unknown and duplicate keys are warned with file:line ([R1] item 9)", "[geometry][yaml]") {
  const std::string base = geometryToYaml(test::reference(), {{"source", "test"}});
  const auto n = static_cast<int>(std::count(base.begin(), base.end(), '\n'));
  {
    yaml::WarningCollector w;
    parseGeometry(base, "p.yaml");
    CHECK(w.messages().empty());  // what the project writes (metadata: included) is clean
  }
  yaml::WarningCollector w;
  const Geometry g = parseGeometry(base + "initial_offset_mm: [1, 2, 3, 4, 5, 6]\nname: second\n", "p.yaml");
  INFO(w.text());
  REQUIRE(w.messages().size() == 2);
  CHECK(w.messages()[0].rfind("p.yaml:" + std::to_string(n + 2) + ": name: given twice (also at line 2); the one at "
                              "line 2 is used, this one is ignored", 0) == 0);
  CHECK(w.messages()[1].rfind("p.yaml:" + std::to_string(n + 1) + ": initial_offset_mm: unknown key, ignored", 0) == 0);
  CHECK(g.name == test::reference().name);  // the first one wins, as the warning says
}
