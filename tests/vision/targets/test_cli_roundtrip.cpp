// [V1] acceptance 4 through the command line: `stewart targets generate`
// writes a PNG sheet of every N = 12 ID; the sheet is perspective-warped,
// blurred and noised, and `stewart targets detect --json` reads the IDs back.
#include "random_view.hpp"
#include "vision/targets/renderer.hpp"
#include "vision/targets/ring_code.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <filesystem>
#include <set>

using namespace stewart::vision::targets;

namespace {

std::string run(const std::string& cmd, int& status) {
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) { status = -1; return out; }
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  status = pclose(p);
  return out;
}

}  // namespace

TEST_CASE("stewart targets generate → warp → stewart targets detect returns every printed ID (N = 12)") {
  const std::string exe = std::string(STEWART_BIN_DIR) + "/stewart";
  REQUIRE(std::filesystem::exists(exe));
  const auto dir = std::filesystem::temp_directory_path() / "stewart_v1_cli";
  std::filesystem::create_directories(dir);
  const std::string sheet = (dir / "sheet.png").string(), view = (dir / "view.png").string();
  int st = 0;
  run(exe + " targets generate --bits 12 --ids 1-147 --dot-mm 3 --dpi 200 --out " + sheet, st);
  REQUIRE(st == 0);
  const cv::Mat s = cv::imread(sheet, cv::IMREAD_GRAYSCALE);
  REQUIRE_FALSE(s.empty());
  const float w = static_cast<float>(s.cols), h = static_cast<float>(s.rows);
  const cv::Point2f src[4] = {{0, 0}, {w, 0}, {w, h}, {0, h}};
  const cv::Point2f dst[4] = {{0.08f * w, 0.02f * h}, {0.95f * w, 0.10f * h}, {0.90f * w, 0.97f * h}, {0.03f * w, 0.88f * h}};
  cv::Mat warped, f;
  cv::warpPerspective(s, warped, cv::getPerspectiveTransform(src, dst), s.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
                      cv::Scalar(128));
  warped.convertTo(f, CV_32F);
  REQUIRE(cv::imwrite(view, finishImage(f, {0.8, 2.0, 5})));
  const std::string out = run(exe + " targets detect --bits 12 --json " + view, st);
  REQUIRE(st == 0);
  const nlohmann::json j = nlohmann::json::parse(out);
  std::set<int> got;
  for (const auto& t : j.at(0).at("targets")) got.insert(t.at("id").get<int>());
  std::set<int> printed;
  for (int i = 1; i <= 147; ++i) printed.insert(i);
  std::printf("\n  CLI round trip N = 12: printed %zu, detected %zu\n", printed.size(), got.size());
  CHECK(got == printed);
  // bad input: unreadable file and unsupported N give exit status 2 and a message
  run(exe + " targets detect " + (dir / "missing.png").string() + " 2>/dev/null", st);
  CHECK(WEXITSTATUS(st) == 2);
  run(exe + " targets generate --bits 11 --ids 1 --out " + (dir / "x.svg").string() + " 2>/dev/null", st);
  CHECK(WEXITSTATUS(st) == 2);
  std::filesystem::remove_all(dir);
}

TEST_CASE("stewart targets detect --json reports one ID read twice as duplicates with a reason, not as targets") {
  const std::string exe = std::string(STEWART_BIN_DIR) + "/stewart";
  REQUIRE(std::filesystem::exists(exe));
  const auto dir = std::filesystem::temp_directory_path() / "stewart_v3_cli_dup";
  std::filesystem::create_directories(dir);
  const std::string view = (dir / "dup.png").string();
  REQUIRE(cv::imwrite(view, test::duplicateIdScene()));
  int st = 0;
  const std::string out = run(exe + " targets detect --bits 12 --scheme cctdecode --json " + view, st);
  REQUIRE(st == 0);
  const nlohmann::json j = nlohmann::json::parse(out).at(0);
  REQUIRE(j.at("targets").size() == 1);
  CHECK(j.at("targets").at(0).at("id") == 33);
  REQUIRE(j.contains("duplicates"));
  REQUIRE(j.at("duplicates").size() == 2);
  for (const auto& d : j.at("duplicates")) {
    CHECK(d.at("id") == 15);
    CHECK(d.at("duplicate") == true);
    CHECK(d.at("reason").get<std::string>().find("more than one place") != std::string::npos);
  }
  std::filesystem::remove_all(dir);
}
