#include "common/config_error.hpp"
#include "kinematics/dataset.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>

using namespace stewart;

namespace {
const char* kHeader = "q1_mm,q2_mm,q3_mm,q4_mm,q5_mm,q6_mm,x_mm,y_mm,z_mm,alpha_deg,beta_deg,gamma_deg,set\n";
std::string datasetErrorOf(const std::string& text) {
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
  CHECK(datasetErrorOf("q1_mm,x_mm\n").find("alpha_deg") != std::string::npos);
  std::string e = datasetErrorOf(std::string(kHeader) + "1,2,3,4,5,6,7,8,9,0,0,0,calibration\n1,2,x,4,5,6,7,8,9,0,0,0,calibration\n");
  CHECK(e.find("data.csv:3: q3_mm") != std::string::npos);
  e = datasetErrorOf(std::string(kHeader) + "1,2,3,4,5,6,7,8,9,0,0,nan,calibration\n");
  CHECK(e.find("gamma_deg") != std::string::npos);
  CHECK(e.find("finite") != std::string::npos);
  e = datasetErrorOf(std::string(kHeader) + "1,2,3\n");
  CHECK(e.find("data.csv:2") != std::string::npos);
  CHECK(e.find("cells") != std::string::npos);
  e = datasetErrorOf(std::string(kHeader) + "1,2,3,4,5,6,7,8,9,0,0,0,training\n");
  CHECK(e.find("set") != std::string::npos);
  CHECK(datasetErrorOf("").find("no header") != std::string::npos);
  CHECK_THROWS_AS(loadDataset("/nonexistent.csv"), ConfigError);
}

TEST_CASE("dataset numbers are decimal only: 0x10 is refused, not read as 16") {
  std::string e = datasetErrorOf(std::string(kHeader) + "0x10,2,3,4,5,6,7,8,9,0,0,0,calibration\n");
  CHECK(e.find("data.csv:2: q1_mm") != std::string::npos);
  CHECK(e.find("not a decimal number: '0x10'") != std::string::npos);
  for (const char* bad : {"inf", "1e", ".", "+", "1.2.3", "0X1p3", "1e+"})
    CHECK_FALSE(datasetErrorOf(std::string(kHeader) + "1,2,3,4,5,6,7,8," + bad + ",0,0,0,calibration\n").empty());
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
  CHECK(datasetErrorOf("# daemon\n" + header + "0,calibration,1,1,2,3,4,5,6,7,8,9,0,0,0,-0.01,0.02,0.03,0.001,0.002,0.004,1,0\n")
            .find("sigma_x_mm") != std::string::npos);
}

TEST_CASE("dataset size limit: more rows than DatasetLimits::max_rows are refused, naming the limit ([R1] item 5)",
          "[dataset][limits]") {
  std::string text = kHeader;
  for (int k = 0; k < 5; ++k) text += "1,2,3,4,5,6,7,8,520,0,0,0,calibration\n";
  DatasetLimits lim;
  lim.max_rows = 5;
  lim.option = "--max-rows";
  CHECK(parseDataset(text, "d.csv", lim).calibration.size() == 5);
  lim.max_rows = 4;
  try {
    parseDataset(text, "d.csv", lim);
    FAIL("a dataset above the row limit was accepted");
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    CHECK(m.rfind("d.csv:6: more than 4 data rows, the limit", 0) == 0);  // refused at the first row too many
    CHECK(m.find("raise the limit with --max-rows N") != std::string::npos);
  }
}

TEST_CASE("dataset size limit: a file larger than the byte allowance is refused before it is read ([R1] item 5)",
          "[dataset][limits]") {
  DatasetLimits lim;
  lim.max_rows = 2;
  lim.option = "--max-rows";
  const std::string path = "/tmp/stewart-test-dataset-bytes.csv";
  {
    std::ofstream f(path);
    f << kHeader << "1,2,3,4,5,6,7,8,520,0,0,0,calibration\n";
    for (std::uint64_t b = 0; b <= lim.maxBytes(); b += 64) f << "#" << std::string(62, 'x') << "\n";
  }
  try {
    loadDataset(path, lim);
    FAIL("a file above the byte limit was read");
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    CHECK(m.find(path + ": ") == 0);
    CHECK(m.find("bytes, more than the " + std::to_string(lim.maxBytes()) + " bytes allowed for 2 data rows") !=
          std::string::npos);
    CHECK(m.find("not read") != std::string::npos);
  }
  lim.max_rows = 1000;  // the same file under a larger limit: one row, read line by line
  CHECK(loadDataset(path, lim).calibration.size() == 1);
  std::remove(path.c_str());
}

TEST_CASE("dataset: loadDataset (streamed from the file) and parseDataset give the same samples", "[dataset]") {
  const std::string text = std::string("# c\n") + kHeader + "1,2,3,4,5,6,7,8,520,1.5,-2,3,calibration\n" +
                           "  0.5 , 0,0,0,0,0,0,0,510,0,0,0, validation \r\n" + "6,5,4,3,2,1,0,0,500,0,0,0,\n";
  const std::string path = "/tmp/stewart-test-dataset-stream.csv";
  std::ofstream(path) << text;
  const Dataset a = loadDataset(path), b = parseDataset(text, path);
  REQUIRE(a.calibration.size() == 2);
  REQUIRE(a.validation.size() == 1);
  CHECK(a.validation[0].q[0] == 0.5);
  CHECK(a.calibration_rows == std::vector<int>{0, 2});
  CHECK(a.validation_rows == std::vector<int>{1});
  for (std::size_t k = 0; k < 2; ++k) {
    CHECK(a.calibration[k].q == b.calibration[k].q);
    CHECK(a.calibration[k].measured.t == b.calibration[k].measured.t);
    CHECK(a.calibration[k].measured.angles == b.calibration[k].measured.angles);
  }
  std::remove(path.c_str());
}
