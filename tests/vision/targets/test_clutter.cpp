// [V3] acceptance: zero false detections on a clutter set — the natural images
// of opencv-doc examples/data, frames of the ViSP image sequences (cube, mbt,
// ellipse-1, line, mire-2, warp, circle grids, Klimt, Solvay, AprilTag …) and
// rendered clutter scenes (ellipses, rings, arcs, text, checkerboards, blur and
// noise) — for every scheme and N = 8…16, polarity auto, default options.
// STEWART_CLUTTER_SCAN=1 also counts them for --min-dot-px 5…9 (how the default was chosen).
#include "vision/grey_image.hpp"
#include "vision/targets/detector.hpp"
#include "vision/targets/renderer.hpp"

#include <catch2/catch.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <regex>

using namespace stewart::vision::targets;

namespace {

std::vector<std::string> imagesIn(const std::string& dir, std::size_t max_files) {
  std::vector<std::string> all;
  if (!std::filesystem::exists(dir)) return all;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
    const std::string ext = e.path().extension().string();
    if (e.is_regular_file() && (ext == ".jpg" || ext == ".jpeg" || ext == ".png" || ext == ".pgm" || ext == ".ppm"))
      all.push_back(e.path().string());
  }
  std::sort(all.begin(), all.end());
  if (all.size() <= max_files) return all;
  std::vector<std::string> some;  // evenly spaced frames of a sequence
  for (std::size_t i = 0; i < max_files; ++i) some.push_back(all[i * all.size() / max_files]);
  return some;
}

// A rendered scene of things that are not ring targets: plain dots and
// ellipses, rings with gaps, arcs, lines, text, a checkerboard; blurred, noisy.
cv::Mat clutterScene(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  cv::Mat m(480, 640, CV_8UC1, cv::Scalar(static_cast<int>(40 + 170 * U(rng))));
  auto grey = [&] { return cv::Scalar(static_cast<int>(255 * U(rng))); };
  for (int i = 0; i < 40; ++i) {
    const cv::Point c(static_cast<int>(640 * U(rng)), static_cast<int>(480 * U(rng)));
    const cv::Size ax(static_cast<int>(3 + 30 * U(rng)), static_cast<int>(3 + 30 * U(rng)));
    const double ang = 360 * U(rng);
    switch (static_cast<int>(6 * U(rng))) {
      case 0: cv::ellipse(m, c, ax, ang, 0, 360, grey(), cv::FILLED, cv::LINE_AA); break;
      case 1: cv::ellipse(m, c, ax, ang, 0, 360, grey(), static_cast<int>(1 + 4 * U(rng)), cv::LINE_AA); break;
      case 2: {  // dot inside an arc-broken ring
        const cv::Scalar g = grey();
        cv::ellipse(m, c, ax / 3, ang, 0, 360, g, cv::FILLED, cv::LINE_AA);
        for (double a0 = 0; a0 < 360; a0 += 20 + 60 * U(rng))
          cv::ellipse(m, c, ax, ang, a0, a0 + 10 + 40 * U(rng), g, std::max(1, ax.height / 3), cv::LINE_AA);
        break;
      }
      case 3: cv::line(m, c, c + cv::Point(ax.width * 3, ax.height * 2), grey(), static_cast<int>(1 + 5 * U(rng)),
                       cv::LINE_AA); break;
      case 4: cv::putText(m, "O0o@Q8%", c, cv::FONT_HERSHEY_SIMPLEX, 0.4 + 2 * U(rng), grey(),
                          static_cast<int>(1 + 3 * U(rng)), cv::LINE_AA); break;
      default: {
        const int sq = static_cast<int>(4 + 12 * U(rng));
        for (int y = 0; y < 5; ++y)
          for (int x = 0; x < 5; ++x)
            if ((x + y) % 2) cv::rectangle(m, cv::Rect(c.x + x * sq, c.y + y * sq, sq, sq), grey(), cv::FILLED);
      }
    }
  }
  cv::Mat f;
  m.convertTo(f, CV_32F);
  cv::GaussianBlur(f, f, cv::Size(0, 0), 0.5 + U(rng));
  cv::Mat noise(f.size(), CV_32F);
  cv::randn(noise, 0, 2.0);
  f += noise;
  f.convertTo(m, CV_8U);
  return m;
}

}  // namespace

TEST_CASE("no false detections on the clutter set, every scheme and N, polarity auto") {
  std::vector<cv::Mat> images;
  std::vector<std::string> names;
  const std::regex chessboard_pair(".*(left|right)[0-9][0-9]\\.jpg");
  for (const std::string& f : imagesIn("/usr/share/doc/opencv-doc/examples/data/", 1000)) {
    if (std::regex_match(f, chessboard_pair)) continue;  // 28 near-identical chessboards: 2 kept below
    names.push_back(f);
  }
  names.push_back("/usr/share/doc/opencv-doc/examples/data/left01.jpg");
  names.push_back("/usr/share/doc/opencv-doc/examples/data/right07.jpg");
  const std::string visp = "/usr/share/visp-images-data/ViSP-images/";
  for (const char* seq : {"cube", "mbt", "mbt-depth", "ellipse-1", "line", "mire-2", "warp", "circle", "calibration",
                          "Klimt", "Solvay", "AprilTag", "faces", "Gaussian-filter", "ellipse", "mire"})
    for (const std::string& f : imagesIn(visp + seq, 12)) names.push_back(f);
  for (const std::string& f : names) {
    const auto g = stewart::vision::readGrey8(f);
    if (g.ok) images.push_back(g.grey);
  }
  const std::size_t natural = images.size();
  for (std::uint64_t s = 1; s <= 40; ++s) images.push_back(clutterScene(s));
  if (natural < 40) WARN("few natural images found (opencv-doc / visp-images-data installed?): " << natural);

  std::vector<double> min_dots{DetectorOptions{}.min_dot_diameter_px};
  if (std::getenv("STEWART_CLUTTER_SCAN")) min_dots = {5, 6, 7, 8, 9};
  for (const double min_dot : min_dots) {
    int false_detections = 0, withheld = 0, runs = 0;
    long candidates = 0;
    for (const RingScheme sc : {RingScheme::Schneider, RingScheme::CctDecode})
      for (const int n : {8, 10, 12, 14, 16}) {
        DetectorOptions o;
        o.bits = n;
        o.scheme = sc;
        o.min_dot_diameter_px = min_dot;
        RingTargetDetector det(o);
        for (std::size_t i = 0; i < images.size(); ++i) {
          const auto& ds = det.detect(images[i]);
          ++runs;
          candidates += det.rejects().candidates;
          false_detections += static_cast<int>(ds.size());
          withheld += static_cast<int>(det.duplicateIds().size());
          for (const auto& d : det.duplicateIds())
            UNSCOPED_INFO("image " << i << ": withheld as a duplicate ID: N=" << n << " " << toString(sc) << " ID "
                                   << d.id << " at " << d.centre.x() << "," << d.centre.y());
          for (const auto& d : ds)
            UNSCOPED_INFO((i < natural ? "image " + std::to_string(i) : "rendered clutter " + std::to_string(i - natural))
                          << ": false detection N=" << n << " " << toString(sc) << " ID " << d.id << " at "
                          << d.centre.x() << "," << d.centre.y() << " (min dot " << min_dot << " px)");
        }
      }
    std::printf("\n  clutter: %zu natural images + %zu rendered scenes, 10 scheme/N configurations, min dot %.0f px: "
                "%d runs, %ld candidates, %d false detections (and %d withheld as duplicate IDs)\n",
                natural, images.size() - natural, min_dot, runs, candidates, false_detections, withheld);
    if (min_dot == DetectorOptions{}.min_dot_diameter_px) CHECK(false_detections == 0);
  }
}
