#include "kinematics/config_error.hpp"
#include "kinematics/dataset.hpp"

#include <catch2/catch.hpp>

using namespace stewart;

namespace {
const char* kHeader = "q1_mm,q2_mm,q3_mm,q4_mm,q5_mm,q6_mm,x_mm,y_mm,z_mm,alpha_deg,beta_deg,gamma_deg,set\n";
std::string errorOf(const std::string& text) {
  try {
    parseDataset(text, "data.csv");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("dataset CSV parses rows, units and sets") {
  const std::string text = std::string("# comment\n") + kHeader + "1,2,3,4,5,6,7,8,9,90,0,-90,calibration\n\n" +
                           "0,0,0,0,0,0,0,0,520,0,0,0,validation\n";
  const Dataset d = parseDataset(text, "data.csv");
  REQUIRE(d.calibration.size() == 1);
  REQUIRE(d.validation.size() == 1);
  CHECK(d.calibration[0].q[5] == 6);
  CHECK(d.calibration[0].measured.angles[0] == Approx(M_PI / 2));
  CHECK(d.calibration[0].measured.angles[2] == Approx(-M_PI / 2));
  const Dataset back = parseDataset(datasetToCsv(d), "round.csv");
  CHECK(back.calibration[0].measured.angles[0] == Approx(M_PI / 2).epsilon(1e-15));
  CHECK(back.validation[0].measured.t[2] == 520);
}

TEST_CASE("dataset errors name file, line and column") {
  CHECK(errorOf("q1_mm,x_mm\n").find("alpha_deg") != std::string::npos);
  std::string e = errorOf(std::string(kHeader) + "1,2,3,4,5,6,7,8,9,0,0,0,calibration\n1,2,x,4,5,6,7,8,9,0,0,0,calibration\n");
  CHECK(e.find("data.csv:3: q3_mm") != std::string::npos);
  e = errorOf(std::string(kHeader) + "1,2,3,4,5,6,7,8,9,0,0,nan,calibration\n");
  CHECK(e.find("gamma_deg") != std::string::npos);
  CHECK(e.find("finite") != std::string::npos);
  e = errorOf(std::string(kHeader) + "1,2,3\n");
  CHECK(e.find("data.csv:2") != std::string::npos);
  CHECK(e.find("cells") != std::string::npos);
  e = errorOf(std::string(kHeader) + "1,2,3,4,5,6,7,8,9,0,0,0,training\n");
  CHECK(e.find("set") != std::string::npos);
  CHECK(errorOf("").find("no header") != std::string::npos);
  CHECK_THROWS_AS(loadDataset("/nonexistent.csv"), ConfigError);
}
