// [V1] acceptance 4: sheets from the generator (rasterised PNG, written and
// read back), perspective-warped, blurred and noised, decode to the printed IDs.
#include "vision/targets/detector.hpp"
#include "vision/targets/renderer.hpp"
#include "vision/targets/sheet.hpp"

#include <catch2/catch.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <filesystem>
#include <random>
#include <set>

using namespace stewart::vision::targets;

namespace {

std::set<int> roundTrip(const SheetOptions& so, unsigned seed) {
  const cv::Mat sheet = sheetRaster(so);
  const std::string path =
      (std::filesystem::temp_directory_path() / ("stewart_v1_sheet_" + std::to_string(seed) + ".png")).string();
  REQUIRE(cv::imwrite(path, sheet));
  const cv::Mat back = cv::imread(path, cv::IMREAD_GRAYSCALE);
  std::filesystem::remove(path);
  REQUIRE(back.size() == sheet.size());
  // A perspective view: corners pulled in by up to 12 % of the size.
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> U(0.0f, 0.12f);
  const float w = static_cast<float>(back.cols), h = static_cast<float>(back.rows);
  const cv::Point2f src[4] = {{0, 0}, {w, 0}, {w, h}, {0, h}};
  const cv::Point2f dst[4] = {{U(rng) * w, U(rng) * h}, {w - U(rng) * w, U(rng) * h},
                              {w - U(rng) * w, h - U(rng) * h}, {U(rng) * w, h - U(rng) * h}};
  cv::Mat warped;
  cv::warpPerspective(back, warped, cv::getPerspectiveTransform(src, dst), back.size(), cv::INTER_LINEAR,
                      cv::BORDER_CONSTANT, cv::Scalar(128));
  cv::Mat f;
  warped.convertTo(f, CV_32F);
  const cv::Mat img = finishImage(f, {0.7, 2.0, seed});
  DetectorOptions o;
  o.bits = so.bits;
  o.scheme = so.scheme;
  RingTargetDetector det(o);
  std::set<int> got;
  for (const auto& d : det.detect(img)) CHECK(got.insert(d.id).second);  // each ID once
  return got;
}

}  // namespace

TEST_CASE("generate → rasterise → warp → decode: every ID at N = 12") {
  const RingCodebook book(12, RingScheme::Schneider);
  for (const Polarity pol : {Polarity::Light, Polarity::Dark}) {
    SheetOptions so;
    so.bits = 12;
    so.ids = book.ids();
    so.dot_mm = 3.0;
    so.dpi = 200;  // dot ≈ 24 px
    so.polarity = pol;
    const std::set<int> printed(so.ids.begin(), so.ids.end());
    const std::set<int> got = roundTrip(so, pol == Polarity::Light ? 1u : 2u);
    std::printf("\n  N = 12 %s: printed %zu IDs, decoded %zu\n", toString(pol), printed.size(), got.size());
    CHECK(got == printed);
  }
}

TEST_CASE("generate → rasterise → warp → decode: 100 sampled IDs at N = 14, and CCTDecode") {
  const RingCodebook book(14, RingScheme::Schneider);
  std::vector<int> ids = book.ids();
  std::mt19937 rng(14);
  std::shuffle(ids.begin(), ids.end(), rng);
  ids.resize(100);
  SheetOptions so;
  so.bits = 14;
  so.ids = ids;
  so.dot_mm = 3.0;
  so.dpi = 200;
  const std::set<int> printed(ids.begin(), ids.end());
  const std::set<int> got = roundTrip(so, 3u);
  std::printf("\n  N = 14: printed %zu IDs, decoded %zu\n", printed.size(), got.size());
  CHECK(got == printed);

  const RingCodebook cct(12, RingScheme::CctDecode);
  SheetOptions sc = so;
  sc.bits = 12;
  sc.scheme = RingScheme::CctDecode;
  const std::vector<int> cct_ids = cct.ids();
  sc.ids.assign(cct_ids.begin(), cct_ids.begin() + 60);
  const std::set<int> cprinted(sc.ids.begin(), sc.ids.end());
  CHECK(roundTrip(sc, 4u) == cprinted);
}

TEST_CASE("the SVG sheet has one group per target, the segments of its code and a scale bar") {
  SheetOptions so;
  so.ids = {15, 16, 17, 18};
  const std::string svg = sheetSvg(so);
  for (const int id : so.ids) CHECK(svg.find("id=\"target-" + std::to_string(id) + "\"") != std::string::npos);
  CHECK(svg.find("id=\"scale-bar\"") != std::string::npos);
  const RingCodebook book(14, RingScheme::Schneider);
  std::size_t paths = 0;
  for (std::size_t p = svg.find("<path"); p != std::string::npos; p = svg.find("<path", p + 1)) ++paths;
  std::size_t ones = 0;
  for (const int id : so.ids) ones += static_cast<std::size_t>(__builtin_popcount(*book.codeOf(id)));
  CHECK(paths == ones);
  CHECK(svg.find("width=\"210.0000mm\"") != std::string::npos);
  so.ids = {517};
  CHECK_FALSE(checkSheetOptions(so).empty());
}
