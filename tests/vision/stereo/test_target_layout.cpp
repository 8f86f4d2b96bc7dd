// Layout files (config/targets/*.yaml) and their error messages.
#include "common/config_error.hpp"
#include "common/yaml_util.hpp"
#include "vision/stereo/target_layout.hpp"

#include <algorithm>

#include <catch2/catch.hpp>

using namespace stewart::vision;

namespace {
const std::string kGood = R"(name: t
scheme: schneider
bits: 12
clusters:
  bb:
    origin: circle
    x_toward: 56
    targets:
      - {id: 53, mm: [0, 25, 0]}
      - {id: 54, mm: [-25, 0, 0]}
      - {id: 55, mm: [0, -25, 0]}
      - {id: 56, mm: [25, 0, 0]}
  aa:
    origin: circle
    x_toward: 18
    targets:
      - {id: 15, mm: [0, 25, 0]}
      - {id: 16, mm: [-25, 0, 0]}
      - {id: 17, mm: [0, -25, 0]}
      - {id: 18, mm: [25, 0, 0]}
  ee:
    origin: 37
    x_toward: 39
    targets:
      - {id: 36, mm: [25, 25, 0]}
      - {id: 37, mm: [0, 0, 0]}
      - {id: 38, mm: [25, -25, 0]}
      - {id: 39, mm: [50, 0, 0]}
transforms:
  B_T_bb: {t_mm: [0, 0, 12], angles_deg: [0, 0, 90]}
)";

std::string replaced(std::string s, const std::string& a, const std::string& b) {
  const auto p = s.find(a);
  REQUIRE(p != std::string::npos);
  return s.replace(p, a.size(), b);
}
}  // namespace

TEST_CASE("the committed layouts load", "[stereo][layout]") {
  for (const char* f : {"reference_layout.yaml", "paper_layout.yaml"}) {
    const TargetLayout l = loadTargetLayout(std::string(STEWART_SOURCE_DIR) + "/config/targets/" + f);
    CHECK(l.bb.ids == std::vector<int>{53, 54, 55, 56});
    CHECK(l.aa.ids == std::vector<int>{15, 16, 17, 18});
    CHECK(l.ee.ids == std::vector<int>{36, 37, 38, 39});
    CHECK(l.ee.origin_id == 37);
    CHECK(l.bits == 14);
  }
  const TargetLayout r = loadTargetLayout(std::string(STEWART_SOURCE_DIR) + "/config/targets/reference_layout.yaml");
  for (const auto& p : r.aa.nominal) CHECK(p.head<2>().norm() >= 150.0);  // [V2]: platform targets over r >= 150 mm
}

TEST_CASE("layout: values and fixed transforms", "[stereo][layout]") {
  const TargetLayout l = loadTargetLayoutString(kGood, "t.yaml");
  CHECK(l.bits == 12);
  CHECK(l.family == stewart::vision::TargetFamily::RingCodeSchneider);
  CHECK((l.B_T_bb.translation() - Eigen::Vector3d(0, 0, 12)).norm() < 1e-12);
  CHECK((l.B_T_bb.linear() * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm() < 1e-12);
  CHECK(l.A_T_aa.isApprox(Eigen::Isometry3d::Identity()));
}

TEST_CASE("malformed layouts: file:line:key and what to do", "[stereo][layout]") {
  using Catch::Contains;
  auto fails = [](const std::string& text, const std::string& what) {
    CHECK_THROWS_WITH(loadTargetLayoutString(text, "t.yaml"), Contains(what) && Contains("t.yaml:"));
  };
  fails(replaced(kGood, "schneider", "qr"), "unknown scheme");
  fails(replaced(kGood, "bits: 12", "bits: 13"), "bits");
  fails(replaced(kGood, "x_toward: 18", "x_toward: 19"), "clusters.aa.x_toward");
  fails(replaced(kGood, "origin: 37", "origin: 35"), "not in this cluster");
  fails(replaced(kGood, "{id: 16,", "{id: 15,"), "listed twice");
  fails(replaced(kGood, "{id: 38,", "{id: 53,"), "more than one cluster");
  // Clockwise listing: the nominal frame is not the one the rule builds.
  fails(replaced(replaced(kGood, "{id: 15, mm: [0, 25, 0]}", "{id: 15, mm: [0, -25, 0]}"), "{id: 17, mm: [0, -25, 0]}",
                 "{id: 17, mm: [0, 25, 0]}"),
        "counter-clockwise");
  // Collinear nominal targets.
  fails(replaced(replaced(replaced(replaced(kGood, "[0, 25, 0]}\n      - {id: 54", "[0, 0, 0]}\n      - {id: 54"),
                                   "[-25, 0, 0]}\n      - {id: 55", "[-25, 0, 0]}\n      - {id: 55"),
                          "{id: 55, mm: [0, -25, 0]}", "{id: 55, mm: [10, 0, 0]}"),
                 "{id: 53, mm: [0, 0, 0]}", "{id: 53, mm: [5, 0, 0]}"),
        "collinear");
  fails(replaced(kGood, "      - {id: 37, mm: [0, 0, 0]}\n", ""), "origin target 37");
  fails(replaced(kGood, "[25, 0, 0]}\n  aa:", "[25, 0]}\n  aa:"), "expected 3 numbers");
  CHECK_THROWS_WITH(loadTargetLayoutString("clusters: [", "t.yaml"), Contains("t.yaml:") && Contains("syntax"));
  CHECK_THROWS_AS(loadTargetLayout("/nonexistent/layout.yaml"), stewart::ConfigError);
}

TEST_CASE("layout YAML: unknown and duplicate keys are warned with file:line ([R1] item 9)", "[stereo][layout][yaml]") {
  {
    stewart::yaml::WarningCollector w;
    loadTargetLayoutString(kGood, "layout.yaml");
    CHECK(w.messages().empty());
  }
  const auto n = static_cast<int>(std::count(kGood.begin(), kGood.end(), '\n'));
  stewart::yaml::WarningCollector w;
  const TargetLayout l = loadTargetLayoutString(kGood + "bits: 14\ndot_diamter_mm: 8\n", "layout.yaml");
  INFO(w.text());
  REQUIRE(w.messages().size() == 2);
  CHECK(w.messages()[0].rfind("layout.yaml:" + std::to_string(n + 1) + ": bits: given twice (also at line 3)", 0) == 0);
  CHECK(w.messages()[1].rfind("layout.yaml:" + std::to_string(n + 2) + ": dot_diamter_mm: unknown key", 0) == 0);
  CHECK(l.bits == 12);
}

TEST_CASE("the shipped layouts load without key warnings", "[stereo][layout][yaml]") {
  for (const char* f : {"reference_layout.yaml", "paper_layout.yaml"}) {
    stewart::yaml::WarningCollector w;
    loadTargetLayout(std::string(STEWART_SOURCE_DIR) + "/config/targets/" + f);
    INFO(f << ": " << w.text());
    CHECK(w.messages().empty());
  }
}
