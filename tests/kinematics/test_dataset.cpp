#include "kinematics/config_error.hpp"
#include "kinematics/dataset.hpp"

#include <catch2/catch.hpp>

#include <cmath>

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

TEST_CASE("dataset numbers are decimal only: 0x10 is refused, not read as 16") {
  std::string e = errorOf(std::string(kHeader) + "0x10,2,3,4,5,6,7,8,9,0,0,0,calibration\n");
  CHECK(e.find("data.csv:2: q1_mm") != std::string::npos);
  CHECK(e.find("not a decimal number: '0x10'") != std::string::npos);
  for (const char* bad : {"inf", "1e", ".", "+", "1.2.3", "0X1p3", "1e+"})
    CHECK_FALSE(errorOf(std::string(kHeader) + "1,2,3,4,5,6,7,8," + bad + ",0,0,0,calibration\n").empty());
  const Dataset d = parseDataset(std::string(kHeader) + "-1.5e+2,+2.,.5,4E-1,5,6,7,8,9,0,0,0,calibration\n", "ok.csv");
  CHECK(d.calibration[0].q[0] == -150);
  CHECK(d.calibration[0].q[1] == 2);
  CHECK(d.calibration[0].q[2] == 0.5);
  CHECK(d.calibration[0].q[3] == Approx(0.4));
}

TEST_CASE("the daemon's samples.csv per-axis sigma columns give the covariance, rows are numbered") {
  // The header written by daemon/calibration/calibration_job.cpp (samplesCsv).
  const std::string header =
      "index,set,utime,q1_mm,q2_mm,q3_mm,q4_mm,q5_mm,q6_mm,x_mm,y_mm,z_mm,alpha_deg,beta_deg,gamma_deg,"
      "sigma_x_mm,sigma_y_mm,sigma_z_mm,sigma_alpha_deg,sigma_beta_deg,sigma_gamma_deg,frames_used,frames_rejected\n";
  const std::string text = "# daemon\n" + header +
                           "0,validation,100,1,2,3,4,5,6,7,8,520,0,0,0,0.01,0.02,0.03,0.001,0.002,0.004,10,0\n"
                           "1,calibration,200,1,2,3,4,5,6,7,8,520,0,0,0,0.01,0.02,0.03,0.001,0.002,0.004,10,0\n"
                           "2,calibration,300,1,2,3,4,5,6,7,8,520,0,0,0,0,0,0,0,0,0,1,0\n";
  const Dataset d = parseDataset(text, "samples.csv");
  REQUIRE(d.calibration.size() == 2);
  REQUIRE(d.validation.size() == 1);
  const Sample& s = d.calibration[0];
  REQUIRE(s.has_covariance);
  CHECK(s.covariance(1, 1) == Approx(0.02 * 0.02));
  CHECK(s.covariance(2, 2) == Approx(0.03 * 0.03));
  CHECK(s.covariance(5, 5) == Approx(std::pow(0.004 * M_PI / 180, 2)));
  CHECK(s.covariance(0, 1) == 0);
  CHECK_FALSE(d.calibration[1].has_covariance);  // zero sigma (one frame): falls back to --sigma-*
  CHECK(d.validation_rows == std::vector<int>{0});
  CHECK(d.calibration_rows == std::vector<int>{1, 2});
  CHECK(errorOf("# daemon\n" + header + "0,calibration,1,1,2,3,4,5,6,7,8,9,0,0,0,-0.01,0.02,0.03,0.001,0.002,0.004,1,0\n")
            .find("sigma_x_mm") != std::string::npos);
}
