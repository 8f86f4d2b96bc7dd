// Runs build/bin/stewart as a user would and checks outputs, exit codes and messages.
#include "kinematics/dataset.hpp"
#include "kinematics/geometry_yaml.hpp"
#include "kinematics/simulation.hpp"

#include "encoded_bomb.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <array>
#include <cstdio>
#include <fstream>
#include <sys/wait.h>
#include <unistd.h>

namespace {

struct Run {
  int code = -1;
  std::string out;  // stdout + stderr
};

Run run(const std::string& args) {
  const std::string cmd = std::string(STEWART_BIN_DIR) + "/stewart " + args + " 2>&1";
  Run r;
  FILE* p = ::popen(cmd.c_str(), "r");
  REQUIRE(p);
  std::array<char, 4096> buf{};
  std::size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int st = ::pclose(p);
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

std::string tempDir() {
  char d[] = "/tmp/stewart-cli-XXXXXX";
  REQUIRE(::mkdtemp(d));
  return d;
}

void write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

bool exists(const std::string& path) { return ::access(path.c_str(), F_OK) == 0; }

}  // namespace

TEST_CASE("simulate-identification --json: acceptance 1 for seeds 1..20 through the CLI") {
  for (int seed = 1; seed <= 20; ++seed) {
    const Run r = run("simulate-identification --poses 72 --seed " + std::to_string(seed) + " --json");
    INFO(r.out.substr(0, 400));
    REQUIRE(r.code == 0);
    const auto j = nlohmann::json::parse(r.out);
    CHECK(j["max_abs_param_error_mm"].get<double>() <= 1e-9);
    CHECK(j["poses"].get<int>() == 72);
    const auto& h = j["residual_history"];
    const std::size_t k = std::min<std::size_t>(4, h.size() - 1);
    CHECK(h[k]["residual_norm"].get<double>() <= 1e-12);
    CHECK(j.contains("condition_number_dimensionless"));
    CHECK(j.contains("condition_number_dimensional"));
    for (const char* key : {"before_mean_mm", "before_max_mm", "after_mean_mm", "after_max_mm", "before_mean_deg",
                            "before_max_deg", "after_mean_deg", "after_max_deg", "oracle_mean_mm", "oracle_mean_deg"})
      CHECK(j["validation"].contains(key));
  }
}

TEST_CASE("simulate-identification with noise: acceptance 2, Table 4 printed") {
  Run r = run("simulate-identification --seed 3 --noise-mm 0.015 --noise-deg 0.005 --json");
  REQUIRE(r.code == 0);
  const auto v = nlohmann::json::parse(r.out)["validation"];
  CHECK(v["after_mean_mm"].get<double>() / v["oracle_mean_mm"].get<double>() <= 1.3);
  r = run("simulate-identification --seed 3 --noise-mm 0.015 --noise-deg 0.005");
  REQUIRE(r.code == 0);
  CHECK(r.out.find("Table 4") != std::string::npos);
  CHECK(r.out.find("improvement") != std::string::npos);
}

TEST_CASE("ik / fk / schedule round trip through files") {
  const std::string d = tempDir();
  Run r = run("ik --pose 62 57 -6 -14 12 1 --from-home --json");
  REQUIRE(r.code == 0);
  const auto ik = nlohmann::json::parse(r.out);
  CHECK(ik["in_workspace"].get<bool>());
  std::string q;
  for (double x : ik["q_mm"]) q += " " + std::to_string(x);
  r = run("fk --json --q" + q);
  REQUIRE(r.code == 0);
  const auto fk = nlohmann::json::parse(r.out);
  CHECK(fk["pose"]["t_mm"][0].get<double>() == Approx(62).margin(1e-5));
  CHECK(fk["pose"]["angles_deg"][0].get<double>() == Approx(-14).margin(1e-5));

  r = run("schedule generate --out " + d + "/s.yaml");
  REQUIRE(r.code == 0);
  CHECK(r.out.find("72 calibration poses") != std::string::npos);
  r = run("schedule validate " + d + "/s.yaml");
  CHECK(r.code == 0);
  r = run("schedule generate --poses 20 --validation 5 --out " + d + "/s.csv");
  REQUIRE(r.code == 0);
}

TEST_CASE("identify: dataset in, identified geometry and report out") {
  using namespace stewart;
  const std::string d = tempDir();
  const Geometry g = loadGeometry(std::string(STEWART_SOURCE_DIR) + "/config/platforms/reference.yaml");
  SimulationOptions o;
  o.seed = 4;
  o.validation = 0;
  const SimulationReport sim = simulateIdentification(g, o);
  Dataset ds;
  for (const Pose& X : sim.pose_set.poses) {
    Sample s;
    s.q = inverseKinematics(g, X).q;
    s.measured = forwardKinematics(sim.truth, s.q, X).pose;
    ds.calibration.push_back(s);
  }
  std::mt19937_64 rng(9);
  for (const Pose& X : randomWorkspacePoses(g, PoseSetSpec{}, 10, rng)) {
    Sample s;
    s.q = inverseKinematics(g, X).q;
    s.measured = forwardKinematics(sim.truth, s.q, X).pose;
    ds.validation.push_back(s);
  }
  write(d + "/data.csv", datasetToCsv(ds));
  const Run r = run("identify --data " + d + "/data.csv --out " + d + "/id.yaml --report " + d + "/r.json");
  INFO(r.out);
  REQUIRE(r.code == 0);
  CHECK(r.out.find("Table 4") != std::string::npos);
  const Geometry id = loadGeometry(d + "/id.yaml");
  CHECK((id.parameters() - sim.truth.parameters()).cwiseAbs().maxCoeff() < 1e-9);
  std::ifstream rep(d + "/r.json");
  const auto j = nlohmann::json::parse(rep);
  CHECK(j["converged"].get<bool>());
  CHECK(j["validation"]["after"]["max_mm"].get<double>() < 1e-8);
}

TEST_CASE("bad input: clear messages, non-zero exits, nothing half-written") {
  const std::string d = tempDir();
  Run r = run("fk --platform /nonexistent.yaml --q 0 0 0 0 0 0");
  CHECK(r.code == 2);
  CHECK(r.out.find("/nonexistent.yaml") != std::string::npos);

  write(d + "/broken.yaml", "name: x\nbase_joints_mm: [[1, 2, 3]\n");
  r = run("fk --platform " + d + "/broken.yaml --q 0 0 0 0 0 0");
  CHECK(r.code == 2);
  CHECK(r.out.find("broken.yaml:") != std::string::npos);

  r = run("fk --q 0 0 nan 0 0 0");
  CHECK(r.code != 0);
  r = run("fk --q 900 0 0 0 0 0");
  CHECK(r.code == 1);
  CHECK(r.out.find("forward kinematics") != std::string::npos);
  r = run("ik --pose 0 0 300 0 0 0 --from-home");
  CHECK(r.code == 1);
  CHECK(r.out.find("stroke") != std::string::npos);
  r = run("ik --pose 0 0 0 0 0");
  CHECK(r.code != 0);

  write(d + "/bad.csv", "q1_mm,q2_mm,q3_mm,q4_mm,q5_mm,q6_mm,x_mm,y_mm,z_mm,alpha_deg,beta_deg,gamma_deg\n1,2,3\n");
  write(d + "/old.yaml", "keep me\n");
  r = run("identify --data " + d + "/bad.csv --out " + d + "/old.yaml");
  CHECK(r.code == 2);
  CHECK(r.out.find("bad.csv:2") != std::string::npos);
  std::ifstream old(d + "/old.yaml");
  std::string first;
  std::getline(old, first);
  CHECK(first == "keep me");

  r = run("simulate-identification --poses 3");
  CHECK(r.code == 2);
  r = run("schedule generate --out /nonexistent-dir/s.yaml");
  CHECK(r.code == 1);
  CHECK_FALSE(exists("/nonexistent-dir/s.yaml"));
}

TEST_CASE("targets detect on a PNG whose header claims 60000 x 60000 exits 2 with the reason ([R1] defect 8)",
          "[cli][bad-input]") {
  const std::string dir = tempDir();
  const auto bomb = stewart::test::pngClaiming(60000, 60000);
  std::ofstream(dir + "/bomb.png", std::ios::binary)
      .write(reinterpret_cast<const char*>(bomb.data()), static_cast<std::streamsize>(bomb.size()));
  const Run r = run("targets detect " + dir + "/bomb.png");  // before the fix: exit 3, an OpenCV assertion
  INFO(r.out);
  CHECK(r.code == 2);
  CHECK(r.out.find("bomb.png: PNG header claims 60000x60000") != std::string::npos);
}
