// Runs build/bin/stewart as a user would and checks outputs, exit codes and messages.
#include "kinematics/dataset.hpp"
#include "kinematics/geometry_yaml.hpp"
#include "kinematics/schedule_io.hpp"
#include "kinematics/simulation.hpp"
#include "kinematics/synthetic_rig.hpp"

#include "encoded_bomb.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <array>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <sstream>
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
  // [R1] defect 9: command-line parse errors are "bad input" (2), not CLI11's own codes (104, 106, 114).
  CHECK(run("ik --pose 1 2").code == 2);             // too few values
  CHECK(run("fk --q 0 0 0 0 0 0 --no-such-flag").code == 2);
  CHECK(run("schedule generate --poses many --out x.yaml").code == 2);
  CHECK(run("--help").code == 0);
  r = run("schedule generate --out /nonexistent-dir/s.yaml");
  CHECK(r.code == 1);
  CHECK_FALSE(exists("/nonexistent-dir/s.yaml"));
}

// [R1] defect 9: `stewart fk` on a platform without `home:` returned the mirror pose below the base
// (exit 0), and q beyond the stroke gave no warning.
TEST_CASE("fk: no home pose still finds the platform above its base, and q beyond the stroke is said", "[R1]") {
  const std::string d = tempDir();
  std::ifstream in(std::string(STEWART_SOURCE_DIR) + "/config/platforms/reference.yaml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto h = text.find("home:");
  REQUIRE(h != std::string::npos);
  text.erase(h, text.find("limits:") - h);  // home: and its two lines
  write(d + "/nohome.yaml", text);
  Run r = run("fk --platform " + d + "/nohome.yaml --q 0 0 0 0 0 0 --json");
  INFO(r.out);
  REQUIRE(r.code == 0);
  const auto j = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  CHECK(j["pose"]["t_mm"][2].get<double>() == Approx(520).margin(1e-6));  // not -440 below the base
  r = run("fk --q 160 0 0 0 0 0");
  CHECK(r.out.find("warning: q1 = 160 mm is outside the stroke [-150, 150] mm") != std::string::npos);
  // A seed below the base gives the mirror solution: refused with what to do, not printed as the pose.
  r = run("fk --q 0 0 0 0 0 0 --seed 0 0 -400 0 0 0");
  CHECK(r.code == 1);
  CHECK(r.out.find("mirror pose below the base") != std::string::npos);
}

// ---- [K2] robust identification, model check, models, true accuracy, pose sets ----

namespace {

using namespace stewart;

Geometry referenceGeometry() {
  return loadGeometry(std::string(STEWART_SOURCE_DIR) + "/config/platforms/reference.yaml");
}

/// The daemon's samples.csv (daemon/calibration/calibration_job.cpp samplesCsv): per-axis sigma columns.
/// `lead` validation rows come first, so calibration sample j is dataset row lead + j.
std::string daemonCsv(const std::vector<Sample>& cal, const std::vector<Sample>& val, std::size_t lead) {
  std::ostringstream os;
  os << std::setprecision(17);
  os << "index,set,utime,q1_mm,q2_mm,q3_mm,q4_mm,q5_mm,q6_mm,x_mm,y_mm,z_mm,alpha_deg,beta_deg,gamma_deg,"
        "sigma_x_mm,sigma_y_mm,sigma_z_mm,sigma_alpha_deg,sigma_beta_deg,sigma_gamma_deg,frames_used,frames_rejected\n";
  int index = 0;
  auto row = [&](const Sample& s, const char* set) {
    os << index++ << "," << set << ",0";
    for (int i = 0; i < kLegs; ++i) os << "," << s.q[i];
    for (int c = 0; c < 3; ++c) os << "," << s.measured.t[c];
    for (int c = 0; c < 3; ++c) os << "," << rad2deg(s.measured.angles[c]);
    os << ",0.015,0.015,0.015,0.005,0.005,0.005,10,0\n";
  };
  for (std::size_t k = 0; k < lead && k < val.size(); ++k) row(val[k], "validation");
  for (const Sample& s : cal) row(s, "calibration");
  for (std::size_t k = lead; k < val.size(); ++k) row(val[k], "validation");
  return os.str();
}

nlohmann::json readJson(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

}  // namespace

TEST_CASE("identify --weighted on the daemon's samples.csv: 3 outliers named by dataset row, model check reported") {
  const std::string d = tempDir();
  const Geometry g = referenceGeometry();
  SyntheticRigOptions o;
  o.seed = 3;
  o.outliers = 3;
  o.validation = 10;
  const SyntheticRig rig = makeSyntheticRig(g, o);
  write(d + "/samples.csv", daemonCsv(rig.calibration, rig.validation, 4));
  Run r = run("identify --weighted --data " + d + "/samples.csv --out " + d + "/id.yaml --report " + d +
              "/r.json --text " + d + "/r.txt");
  INFO(r.out.substr(0, 3000));
  REQUIRE(r.code == 0);
  nlohmann::json j = readJson(d + "/r.json");
  std::vector<int> want;
  for (int k : rig.outlier_indices) want.push_back(4 + k);
  CHECK(j["rejected_samples"].get<std::vector<int>>() == want);
  // The per-axis sigma columns were read: standard deviations and a model check without --sigma-*.
  CHECK(j.contains("std_dev_mm"));
  const auto& mc = j["model_check"];
  REQUIRE(mc["available"].get<bool>());
  CHECK(mc["adequate"].get<bool>());
  for (const char* k : {"chi2_per_dof", "dof", "p_value", "largest_systematic"}) CHECK(mc.contains(k));
  CHECK(j["samples"].size() == 72);
  CHECK(j["samples"][0]["index"].get<int>() == 4);
  CHECK(j["observability"]["weakest"].size() == 3);
  CHECK(r.out.find("Per-sample residuals") != std::string::npos);
  CHECK(r.out.find("Rejected calibration samples (dataset rows") != std::string::npos);
  CHECK(j["validation"]["identified_not_worse"].get<bool>());

  r = run("identify --robust none --weighted --data " + d + "/samples.csv --out " + d + "/id2.yaml --report " + d +
          "/r2.json");
  j = readJson(d + "/r2.json");
  CHECK(j["rejected_samples"].empty());
  CHECK_FALSE(j["model_check"]["adequate"].get<bool>());
  r = run("identify --robust maybe --data " + d + "/samples.csv --out " + d + "/id3.yaml");
  CHECK(r.code == 2);
  CHECK(r.out.find("huber, cauchy or none") != std::string::npos);
}

TEST_CASE("leg scale errors: --model paper is inadequate and names it, paper+scale fits, evaluate --truth") {
  const std::string d = tempDir();
  const Geometry g = referenceGeometry();
  SyntheticRigOptions o;
  o.seed = 2;
  o.scale_error = 0.002;
  const SyntheticRig rig = makeSyntheticRig(g, o);
  Dataset ds;
  ds.calibration = rig.calibration;
  write(d + "/data.csv", datasetToCsv(ds));
  REQUIRE(saveGeometry(d + "/truth.yaml", rig.truth).empty());
  const std::string sig = " --sigma-mm 0.015 --sigma-deg 0.005 --data " + d + "/data.csv";
  Run r = run("identify" + sig + " --out " + d + "/paper.yaml --report " + d + "/p.json");
  REQUIRE(r.code == 0);
  nlohmann::json j = readJson(d + "/p.json");
  CHECK_FALSE(j["model_check"]["adequate"].get<bool>());
  CHECK(j["model_check"]["largest_systematic"] == "leg scale");
  r = run("identify --model paper+scale" + sig + " --out " + d + "/scale.yaml --report " + d + "/s.json");
  REQUIRE(r.code == 0);
  j = readJson(d + "/s.json");
  CHECK(j["model_check"]["adequate"].get<bool>());
  CHECK(j["extension_params"].size() == 6);
  const Geometry id = loadGeometry(d + "/scale.yaml");
  for (int i = 0; i < kLegs; ++i) CHECK(id.k[i] == Approx(rig.truth.k[i]).margin(2e-4));

  r = run("evaluate --truth " + d + "/truth.yaml --geometry " + d + "/scale.yaml --geometry " + d +
          "/paper.yaml --geometry " + d + "/truth.yaml --out " + d + "/e.json");
  INFO(r.out);
  REQUIRE(r.code == 0);
  j = readJson(d + "/e.json");
  CHECK(j["grid_poses"].get<int>() >= 400);
  const double scale_mean = j["results"][0]["stats"]["mean_mm"], paper_mean = j["results"][1]["stats"]["mean_mm"];
  CHECK(scale_mean < 0.5 * paper_mean);
  CHECK(j["results"][2]["stats"]["max_mm"].get<double>() < 1e-9);
  CHECK(j["results"][0]["poses"].size() == j["results"][0]["stats"]["n"].get<std::size_t>());
  CHECK(j["results"][0]["stats"].contains("rms_deg"));
}

TEST_CASE("identify never writes a geometry worse than the nominal on the held-out samples") {
  const std::string d = tempDir();
  const Geometry g = referenceGeometry();
  SyntheticRigOptions o;
  o.seed = 5;
  o.poses = 16;
  o.outliers = 1;
  o.outlier_mm = 10;
  const SyntheticRig rig = makeSyntheticRig(g, o);
  // Held-out samples of a platform that IS the nominal: any identified change makes them worse.
  SyntheticRigOptions nom = o;
  nom.error_mm = 0;
  nom.outliers = 0;
  nom.validation = 12;
  const SyntheticRig exact = makeSyntheticRig(g, nom);
  Dataset ds;
  ds.calibration = rig.calibration;
  ds.validation = exact.validation;
  write(d + "/data.csv", datasetToCsv(ds));
  for (const char* robust : {"none", "huber"}) {
    const std::string out = d + "/id-" + robust + ".yaml";
    const Run r = run(std::string("identify --robust ") + robust + " --data " + d + "/data.csv --out " + out);
    INFO(robust << ": " << r.out.substr(r.out.size() > 600 ? r.out.size() - 600 : 0));
    CHECK(r.code == 1);
    CHECK(r.out.find("worse than the nominal on the held-out samples") != std::string::npos);
    CHECK_FALSE(exists(out));
  }
}

TEST_CASE("schedule optimize writes the schedule format and compares with uniform sets, bad CSV numbers refused") {
  const std::string d = tempDir();
  Run r = run("schedule optimize --candidates 150 --poses 24 --out " + d + "/opt.yaml");
  INFO(r.out);
  REQUIRE(r.code == 0);
  CHECK(r.out.find("uniform (Halton), 24") != std::string::npos);
  CHECK(r.out.find("uniform (Halton), 72") != std::string::npos);
  CHECK(r.out.find("Fig. 2 grid") != std::string::npos);
  CHECK(r.out.find("reachable workspace") != std::string::npos);
  CHECK(r.out.find("cond") != std::string::npos);
  const Schedule s = loadSchedule(d + "/opt.yaml");
  CHECK(s.calibration.size() == 24);
  r = run("schedule validate " + d + "/opt.yaml");
  CHECK(r.code == 0);
  r = run("schedule optimize --candidate-set box --candidates 150 --prior-mm 1.5 --poses 24 --out " + d + "/box.csv");
  CHECK(r.code == 0);
  CHECK(r.out.find("Halton candidates in the box") != std::string::npos);
  CHECK(r.out.find("prior 1.5 mm") != std::string::npos);
  r = run("schedule optimize --candidate-set sphere --out " + d + "/bad.yaml");
  CHECK(r.code == 2);
  CHECK_FALSE(exists(d + "/bad.yaml"));
  r = run("schedule optimize --poses 5 --out " + d + "/few.yaml");
  CHECK(r.code == 2);
  CHECK_FALSE(exists(d + "/few.yaml"));

  write(d + "/hex.csv", "q1_mm,q2_mm,q3_mm,q4_mm,q5_mm,q6_mm,x_mm,y_mm,z_mm,alpha_deg,beta_deg,gamma_deg\n"
                        "0x10,0,0,0,0,0,0,0,520,0,0,0\n");
  r = run("identify --data " + d + "/hex.csv --out " + d + "/hex.yaml");
  CHECK(r.code == 2);
  CHECK(r.out.find("hex.csv:2: q1_mm: not a decimal number: '0x10'") != std::string::npos);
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

TEST_CASE("identify refuses a dataset above --max-rows with exit 2, naming the limit and the option ([R1] item 5)",
          "[cli][bad-input][limits]") {
  using namespace stewart;
  const std::string d = tempDir();
  std::string text = "q1_mm,q2_mm,q3_mm,q4_mm,q5_mm,q6_mm,x_mm,y_mm,z_mm,alpha_deg,beta_deg,gamma_deg\n";
  for (int k = 0; k < 12; ++k) text += "1,2,3,4,5,6,0,0,520,0,0,0\n";
  write(d + "/rows.csv", text);
  Run r = run("identify --max-rows 10 --data " + d + "/rows.csv --out " + d + "/id.yaml");
  INFO(r.out);
  CHECK(r.code == 2);
  CHECK(r.out.find("rows.csv:12: more than 10 data rows, the limit") != std::string::npos);
  CHECK(r.out.find("raise the limit with --max-rows N") != std::string::npos);
  CHECK_FALSE(exists(d + "/id.yaml"));
  // Beyond the byte allowance (N KiB + 64 KiB): refused on the file size, before reading.
  std::string pad = text;
  while (pad.size() < 10 * 1024 + 65536 + 1) pad += "# padding " + std::string(100, '.') + "\n";
  write(d + "/big.csv", pad);
  r = run("identify --max-rows 10 --data " + d + "/big.csv --out " + d + "/id.yaml");
  INFO(r.out);
  CHECK(r.code == 2);
  CHECK(r.out.find("big.csv: " + std::to_string(pad.size()) + " bytes, more than the 75776 bytes allowed for 10 data "
                   "rows") != std::string::npos);
  CHECK(r.out.find("--max-rows N") != std::string::npos);
}
