// [V1] acceptance 2 and bad input: no false detections on natural images,
// clean rejection of unusable input, bounded fuzzing.
#include "vision/grey_image.hpp"
#include "vision/targets/detector.hpp"
#include "vision/targets/renderer.hpp"
#include "vision/targets/tracker.hpp"

#include <catch2/catch.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <filesystem>
#include <random>
#include <regex>

using namespace stewart::vision::targets;
using stewart::vision::readGrey8;
using stewart::vision::toGrey8;

namespace {

cv::Mat oneTarget(int id, double scale, cv::Size size, cv::Point2d at, bool light = true) {
  const RingCodebook book(14, RingScheme::Schneider);
  cv::Mat canvas = makeCanvas(size, light ? 30.0 : 220.0);
  Eigen::Matrix3d H = Eigen::Matrix3d::Identity();
  H(0, 0) = H(1, 1) = scale;
  H(0, 2) = at.x;
  H(1, 2) = at.y;
  paintRingTarget(canvas, ringTarget(book, id, 1.0), H, light ? 220.0 : 30.0, 4);
  return finishImage(canvas, {0.8, 2.0, 7});
}

}  // namespace

TEST_CASE("no false detections on the natural images of opencv-doc examples/data") {
  const std::string dir = "/usr/share/doc/opencv-doc/examples/data/";
  if (!std::filesystem::exists(dir)) {
    WARN("opencv-doc is not installed: " << dir);
    return;
  }
  const std::regex chessboard_pair("(left|right)[0-9][0-9]\\.jpg");
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const std::string name = e.path().filename().string(), ext = e.path().extension().string();
    if ((ext == ".jpg" || ext == ".png") && !std::regex_match(name, chessboard_pair)) files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  REQUIRE(files.size() >= 40);
  struct Config { int bits; RingScheme scheme; };
  int images = 0, false_detections = 0, candidates = 0;
  for (const Config c : {Config{14, RingScheme::Schneider}, Config{12, RingScheme::Schneider},
                         Config{14, RingScheme::CctDecode}}) {
    DetectorOptions o;
    o.bits = c.bits;
    o.scheme = c.scheme;
    RingTargetDetector det(o);
    for (const std::string& f : files) {
      const auto g = readGrey8(f);
      if (!g.ok) continue;  // e.g. a file OpenCV cannot decode: not this test's subject
      ++images;
      const auto& ds = det.detect(g.grey);
      candidates += det.rejects().candidates;
      for (const auto& d : ds) {
        ++false_detections;
        UNSCOPED_INFO(f << ": false detection id " << d.id << " at " << d.centre.x() << "," << d.centre.y() << " a " << d.semi_major << " b " << d.semi_minor << " q " << d.quality << " (N=" << c.bits
                        << ", " << toString(c.scheme) << ")");
      }
    }
  }
  std::printf("\n  natural images: %zu files × 3 configurations = %d runs, %d candidates examined, %d false detections\n",
              files.size(), images, candidates, false_detections);
  CHECK(false_detections == 0);
}

TEST_CASE("bad input is refused or rejected cleanly") {
  RingTargetDetector det;
  SECTION("empty and wrong-type images give no detections") {
    CHECK(det.detect(cv::Mat()).empty());
    CHECK(det.detect(cv::Mat(100, 100, CV_16UC1, cv::Scalar(1000))).empty());
    CHECK(det.detect(cv::Mat(100, 100, CV_8UC3, cv::Scalar(1, 2, 3))).empty());
    CHECK(det.detect(cv::Mat(3, 3, CV_8UC1, cv::Scalar(9))).empty());
  }
  SECTION("16-bit and colour input converts through toGrey8 and then detects") {
    const cv::Mat g = oneTarget(17, 8.0, {160, 160}, {80, 80});
    cv::Mat g16, bgr;
    g.convertTo(g16, CV_16U, 256.0);
    cv::cvtColor(g, bgr, cv::COLOR_GRAY2BGR);
    for (const cv::Mat* m : {&g16, &bgr}) {
      const auto r = toGrey8(*m);
      REQUIRE(r.ok);
      const auto& ds = det.detect(r.grey);
      REQUIRE(ds.size() == 1);
      CHECK(ds[0].id == 17);
    }
    CHECK_FALSE(readGrey8("/nonexistent/file.png").ok);
  }
  SECTION("an image smaller than a target gives nothing") {
    const cv::Mat g = oneTarget(17, 8.0, {160, 160}, {80, 80});
    CHECK(det.detect(g(cv::Rect(60, 60, 40, 40))).empty());
  }
  SECTION("targets cut by the image border are rejected, not mis-decoded") {
    int cut = 0;
    for (int x = 40; x >= 0; x -= 2) {
      const cv::Mat g = oneTarget(300, 8.0, {160, 160}, {static_cast<double>(x), 80});
      for (const auto& d : det.detect(g)) {
        CHECK(d.id == 300);  // when still found, only with its own ID
        cut += (x < 30);      // ring radius 24 px: at x < 30 it is cut (3.65 r margin)
      }
    }
    CHECK(cut == 0);
  }
  SECTION("unsupported N gives an empty codebook and no detections") {
    DetectorOptions o;
    o.bits = 9;
    RingTargetDetector bad(o);
    CHECK(bad.codebook().size() == 0);
    CHECK(bad.detect(oneTarget(17, 8.0, {160, 160}, {80, 80})).empty());
  }
}

TEST_CASE("fuzz: random and corrupted images never crash and never invent IDs") {
  std::mt19937_64 rng(20261212);
  std::uniform_int_distribution<int> size(1, 300), byte(0, 255);
  RingTargetDetector det;
  int found_wrong = 0;
  for (int i = 0; i < 300; ++i) {
    cv::Mat m;
    if (i % 3 == 0) {  // noise of random size
      m.create(size(rng), size(rng), CV_8UC1);
      cv::randu(m, 0, 256);
    } else {           // a real target with random corruption
      m = oneTarget(1 + i % 516, 6.0 + i % 5, {200, 200}, {100.0 + i % 7, 100.0 - i % 5}, i % 2 == 0);
      const int hits = 1 + static_cast<int>(rng() % 2000);
      for (int k = 0; k < hits; ++k) m.at<unsigned char>(static_cast<int>(rng() % 200), static_cast<int>(rng() % 200)) =
                                         static_cast<unsigned char>(byte(rng));
      if (i % 5 == 0) m(cv::Rect(static_cast<int>(rng() % 150), static_cast<int>(rng() % 150), 50, 50)).setTo(byte(rng));
    }
    for (const auto& d : det.detect(m)) {
      if (i % 3 == 0 || d.id != 1 + i % 516) ++found_wrong;
      CHECK(std::isfinite(d.centre.x()));
      CHECK(std::isfinite(d.centre.y()));
    }
  }
  CHECK(found_wrong == 0);
}

TEST_CASE("fuzz: the tracker survives random, corrupted, resized and non-contiguous frames") {
  std::mt19937_64 rng(7);
  TrackerOptions to;
  to.redetect_every = 7;
  TargetTracker tracker(to);
  int wrong = 0;
  for (int f = 0; f < 120; ++f) {
    cv::Mat m = oneTarget(77, 8.0, {240, 200}, {120.0 + (f % 10), 100.0});
    switch (f % 6) {
      case 1: m.setTo(0); break;                                        // blank frame
      case 2: cv::randu(m, 0, 256); break;                              // noise
      case 3: m = m(cv::Rect(10, 10, 180, 150)); break;                 // non-contiguous view
      case 4: m = cv::Mat(static_cast<int>(20 + rng() % 100), static_cast<int>(20 + rng() % 100), CV_8UC1,
                          cv::Scalar(static_cast<int>(rng() % 256)));
              break;                                                    // other size
      default: break;
    }
    for (const auto& d : tracker.update(m)) wrong += d.id != 77;
  }
  CHECK(wrong == 0);
  CHECK(tracker.update(cv::Mat()).empty());
  CHECK(tracker.update(cv::Mat(50, 50, CV_16UC1, cv::Scalar(3))).empty());
}
