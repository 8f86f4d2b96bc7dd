// The `stewart` subcommands of [V2] end to end, on detections of the reference
// scene written as the JSON of `stewart targets detect --json`.
#include "reference_scene.hpp"
#include "rendered_source.hpp"

#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>

using namespace stewart;
using namespace stewart::vision;
using namespace stewart::vision::test;

namespace {

namespace fs = std::filesystem;

struct Run {
  int code;
  std::string out;
};

Run run(const std::string& args, bool with_stderr = false) {
  const std::string cmd = std::string(STEWART_BIN_DIR) + "/stewart " + args + (with_stderr ? " 2>&1" : " 2>/dev/null");
  Run r{0, ""};
  FILE* p = ::popen(cmd.c_str(), "r");
  REQUIRE(p);
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int st = ::pclose(p);
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

void writeDetections(const std::string& path, const Detections& d) {
  nlohmann::json t = nlohmann::json::array();
  for (const auto& x : d) t.push_back({{"id", x.id}, {"code", 0}, {"x", x.centre.x()}, {"y", x.centre.y()}, {"quality", 1.0}});
  std::ofstream(path) << nlohmann::json::array({{{"image", path}, {"targets", t}}}).dump();
}

// n pairs of the scene at `pose`, written to dir; returns "L1 R1 L2 R2 …".
std::string pairs(const ReferenceScene& s, const Pose& pose, int n, const std::string& dir, const std::string& tag,
                  std::mt19937& rng, std::set<int> hidden = {}) {
  std::string list;
  Detections l, r;
  for (int k = 0; k < n; ++k) {
    projectedCentres(0.01)(s, pose, hidden, rng, l, r);
    const std::string a = dir + "/" + tag + std::to_string(k) + "_L.json", b = dir + "/" + tag + std::to_string(k) + "_R.json";
    writeDetections(a, l);
    writeDetections(b, r);
    list += " " + a + " " + b;
  }
  return list;
}

}  // namespace

TEST_CASE("stewart survey, measure, single-point, repeatability, scale-bar-check", "[stereo][cli]") {
  const std::string dir = (fs::temp_directory_path() / "stewart_v2_cli").string();
  fs::create_directories(dir);
  const ReferenceScene s = makeReferenceScene("reference_layout.yaml");
  const std::string layout = std::string(STEWART_SOURCE_DIR) + "/config/targets/reference_layout.yaml";
  std::mt19937 rng(12);

  const Run sv = run("survey --layout " + layout + " --out-layout " + dir + "/surveyed.yaml --out-bb-t-ee " + dir +
                     "/bb_T_ee.yaml --json" + pairs(s, s.home, 20, dir, "home", rng));
  REQUIRE(sv.code == 0);
  const auto js = nlohmann::json::parse(sv.out);
  CHECK(js["aa"]["frames"] == 20);
  CHECK(fs::exists(dir + "/surveyed.yaml"));

  Pose p = s.home;
  p.t += Eigen::Vector3d(10, -8, 15);
  p.angles = Eigen::Vector3d(deg2rad(2), deg2rad(-3), deg2rad(1));
  const std::string one = pairs(s, p, 1, dir, "p", rng);
  const Run m = run("measure --layout " + dir + "/surveyed.yaml --bb-t-ee " + dir + "/bb_T_ee.yaml --json" + one);
  REQUIRE(m.code == 0);
  const auto jm = nlohmann::json::parse(m.out);
  CHECK(jm["ok"] == true);
  CHECK(jm["targets"].size() == 12);
  for (int k = 0; k < 3; ++k) CHECK(std::abs(jm["pose"]["t_mm"][k].get<double>() - p.t[k]) < 0.1);
  CHECK(std::abs(jm["pose"]["angles_deg"][1].get<double>() - (-3.0)) < 0.01);

  const Run sp = run("single-point --id 15 --json" + pairs(s, s.home, 30, dir, "sp", rng));
  REQUIRE(sp.code == 0);
  const auto jsp = nlohmann::json::parse(sp.out);
  CHECK(jsp["n"] == 30);
  CHECK(jsp["accuracy_um"].get<double>() > 0);
  CHECK(jsp["accuracy_um"].get<double>() < 100);
  CHECK(jsp["warning"] == "");

  const Run rp = run("repeatability --layout " + dir + "/surveyed.yaml --bb-t-ee " + dir + "/bb_T_ee.yaml" +
                     pairs(s, p, 15, dir, "rep", rng));
  REQUIRE(rp.code == 0);
  CHECK(rp.out.find("repeatability (Eq. 20") != std::string::npos);
  CHECK(rp.out.find(" 15 ") != std::string::npos);

  // Targets 15 and 17 of {aa} are 360 mm apart: a scale bar.
  const Run sb = run("scale-bar-check --ids 15 17 --length-mm 360 --json" + pairs(s, p, 10, dir, "sb", rng));
  REQUIRE(sb.code == 0);
  const auto jsb = nlohmann::json::parse(sb.out);
  CHECK(jsb["n"] == 10);
  CHECK(std::abs(jsb["mean_error_mm"].get<double>()) < 0.05);

  // Bad input: clear exit codes.
  CHECK(run("measure --layout " + layout + one).code == 2);                          // --chain ee without bb_T_ee
  CHECK(run("measure --layout " + layout + " --chain direct " + dir + "/p0_L.json").code != 0);  // RIGHT missing
  CHECK(run("single-point --id 15 /usr/share/doc/opencv-doc/examples/data/left01.jpg x.jpg").code == 2);
  {
    std::ofstream(dir + "/bad.json") << "[{\"id\": 15, \"x\": \"a\"}]";
  }
  CHECK(run("single-point --id 15 " + dir + "/bad.json " + dir + "/bad.json").code == 2);
  {
    std::ofstream(dir + "/size.json") << "[{\"image\": \"x.png\", \"width\": 1024, \"height\": 768, \"targets\": []}]";
  }
  CHECK(run("single-point --id 15 " + dir + "/size.json " + dir + "/size.json").code == 2);  // not the calibrated 2048x1536
  // One {ee} target hidden in every pair + a 2-target cluster: measure says why.
  const std::string two = pairs(s, p, 1, dir, "two", rng, {15, 16});
  const Run nm = run("measure --layout " + dir + "/surveyed.yaml --bb-t-ee " + dir + "/bb_T_ee.yaml --json" + two);
  CHECK(nm.code == 1);
  CHECK(nlohmann::json::parse(nm.out)["status"].get<std::string>().find("{aa}") != std::string::npos);
  fs::remove_all(dir);
}

// Detections at the exact imaged ellipse centres (no noise), as `stewart targets detect --json` writes
// them: "x", "y" and the dot's "ellipse" {x, y, cov}; with `ellipse` false only "x", "y".
std::string ellipsePairs(const ReferenceScene& s, const Pose& pose, int n, const std::string& dir,
                         const std::string& tag, bool ellipse) {
  std::string list;
  for (int k = 0; k < n; ++k) {
    nlohmann::json side[2] = {nlohmann::json::array(), nlohmann::json::array()};
    for (const auto& t : s.targets(pose)) {
      for (int c = 0; c < 2; ++c) {
        const Vec2 e = viewOf(s, t, pose, c).ellipse_px;
        nlohmann::json j{{"id", t.id}, {"x", e.x()}, {"y", e.y()}, {"cov", {1e-4, 0.0, 1e-4}}};
        if (ellipse) j["ellipse"] = {{"x", e.x()}, {"y", e.y()}, {"cov", {1e-4, 0.0, 1e-4}}};
        side[c].push_back(j);
      }
    }
    const std::string a = dir + "/" + tag + std::to_string(k) + "_L.json", b = dir + "/" + tag + std::to_string(k) + "_R.json";
    std::ofstream(a) << nlohmann::json{{"targets", side[0]}}.dump();
    std::ofstream(b) << nlohmann::json{{"targets", side[1]}}.dump();
    list += " " + a + " " + b;
  }
  return list;
}

TEST_CASE("stewart survey and measure correct the eccentricity of detections that carry their ellipse", "[stereo][cli]") {
  const std::string dir = (fs::temp_directory_path() / "stewart_v2_cli_ellipse").string();
  fs::create_directories(dir);
  const ReferenceScene s = makeReferenceScene("reference_layout.yaml");
  const std::string layout = std::string(STEWART_SOURCE_DIR) + "/config/targets/reference_layout.yaml";
  Pose p = s.home;
  p.t += Eigen::Vector3d(25, -20, 28);
  p.angles = Eigen::Vector3d(deg2rad(4), deg2rad(-4.5), deg2rad(3));
  double err[2];
  for (const bool ellipse : {true, false}) {
    const std::string tag = ellipse ? "e" : "plain";
    REQUIRE(run("survey --layout " + layout + " --out-layout " + dir + "/" + tag + "_s.yaml --out-bb-t-ee " + dir + "/" +
                tag + "_b.yaml" + ellipsePairs(s, s.home, 2, dir, tag + "home", ellipse))
                .code == 0);
    const Run m = run("measure --layout " + dir + "/" + tag + "_s.yaml --bb-t-ee " + dir + "/" + tag + "_b.yaml --json" +
                      ellipsePairs(s, p, 1, dir, tag + "p", ellipse));
    REQUIRE(m.code == 0);
    const auto j = nlohmann::json::parse(m.out);
    Eigen::Vector3d t;
    for (int k = 0; k < 3; ++k) t[k] = j["pose"]["t_mm"][k].get<double>();
    err[ellipse ? 0 : 1] = (t - p.t).norm();
  }
  std::printf("stewart measure on exact ellipse centres: position error %.4f um with \"ellipse\", %.4f um without\n",
              err[0] * 1e3, err[1] * 1e3);
  CHECK(err[0] < 0.2e-3);  // corrected: exact up to the survey's rounding in the YAML
  CHECK(err[1] > 1e-3);    // left in: the survey absorbs most of it, not all
  {
    std::ofstream(dir + "/badell.json") << "[{\"id\": 15, \"x\": 1, \"y\": 2, \"ellipse\": {\"x\": \"a\"}}]";
  }
  CHECK(run("single-point --id 15 " + dir + "/badell.json " + dir + "/badell.json").code == 2);
  fs::remove_all(dir);
}

TEST_CASE("stewart survey - measure - single-point read rendered image pairs with the ring-target detector", "[stereo][cli]") {
  const std::string dir = (fs::temp_directory_path() / "stewart_v2_cli_images").string();
  fs::create_directories(dir);
  const ReferenceScene s = makeReferenceScene("reference_layout.yaml");
  const std::string layout = std::string(STEWART_SOURCE_DIR) + "/config/targets/reference_layout.yaml";
  auto images = [&](const Pose& pose, int n, const std::string& tag, std::uint64_t seed) {
    std::string list;
    for (int k = 0; k < n; ++k) {
      cv::Mat l, r;
      renderPair(s, pose, {}, seed + static_cast<std::uint64_t>(k), l, r);
      const std::string a = dir + "/" + tag + std::to_string(k) + "_L.png", b = dir + "/" + tag + std::to_string(k) + "_R.png";
      cv::imwrite(a, l, {cv::IMWRITE_PNG_COMPRESSION, 1});
      cv::imwrite(b, r, {cv::IMWRITE_PNG_COMPRESSION, 1});
      list += " " + a + " " + b;
    }
    return list;
  };
  const Run sv = run("survey --layout " + layout + " --out-layout " + dir + "/s.yaml --out-bb-t-ee " + dir + "/b.yaml" +
                     images(s.home, 4, "home", 100));
  REQUIRE(sv.code == 0);
  Pose p = s.home;
  p.t += Eigen::Vector3d(12, -9, 14);
  p.angles = Eigen::Vector3d(deg2rad(2), deg2rad(-3), deg2rad(1.5));
  const Run m = run("measure --layout " + dir + "/s.yaml --bb-t-ee " + dir + "/b.yaml --json" + images(p, 1, "p", 200));
  REQUIRE(m.code == 0);
  const auto jm = nlohmann::json::parse(m.out);
  CHECK(jm["ok"] == true);
  CHECK(jm["targets"].size() == 12);
  Eigen::Vector3d t;
  for (int k = 0; k < 3; ++k) t[k] = jm["pose"]["t_mm"][k].get<double>();
  std::printf("stewart measure on a rendered pair: position error %.1f um (survey of 4 pairs)\n", (t - p.t).norm() * 1e3);
  CHECK((t - p.t).norm() < 0.05);
  const Run sp = run("single-point --id 15 --layout " + layout + " --json" + images(s.home, 30, "sp", 400));
  REQUIRE(sp.code == 0);
  const auto jsp = nlohmann::json::parse(sp.out);
  CHECK(jsp["n"] == 30);
  std::printf("stewart single-point on 30 rendered pairs: %.1f um\n", jsp["accuracy_um"].get<double>());
  CHECK(jsp["accuracy_um"].get<double>() < 40);
  // An image of another size than the calibration, and a file that is no image: exit 2 with the reason.
  cv::imwrite(dir + "/small.png", cv::Mat(480, 640, CV_8UC1, cv::Scalar(30)));
  const Run bad = run("single-point --id 15 " + dir + "/small.png " + dir + "/small.png", true);
  CHECK(bad.code == 2);
  CHECK(bad.out.find("small.png") != std::string::npos);
  { std::ofstream(dir + "/noimage.png") << "not an image"; }
  CHECK(run("single-point --id 15 " + dir + "/noimage.png " + dir + "/noimage.png").code == 2);
  fs::remove_all(dir);
}

TEST_CASE("stewart stereo-calibrate on the opencv-doc pairs (--json)", "[stereo][cli]") {
  const std::string d = "/usr/share/doc/opencv-doc/examples/data";
  const std::string out = (fs::temp_directory_path() / "stewart_v2_cli_stereo.yaml").string();
  const Run r = run("stereo-calibrate --left '" + d + "/left[0-9]*.jpg' --right '" + d +
                    "/right[0-9]*.jpg' --board chessboard:9x6:25 --out " + out + " --json");
  REQUIRE(r.code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["rms_px"].get<double>() <= 0.50);
  CHECK(j["epipolar_px"].get<double>() <= 0.33);
  CHECK(j["views_used"].get<int>() + j["views_rejected"].get<int>() == 13);
  CHECK(fs::exists(out));
  CHECK(run("stereo-calibrate --left '" + d + "/left0*.jpg' --right '" + d + "/right*.jpg' --board chessboard:9x6:25 --out " +
            out).code == 2);
  fs::remove(out);
}
