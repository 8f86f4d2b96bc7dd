// [V1] acceptance 3: vpDot2 tracking on a rendered 300-frame sequence and on
// the real 4-dot sequence of Debian's visp-images-data (ViSP-images/mire-2).
#include "vision/targets/renderer.hpp"
#include "vision/targets/tracker.hpp"

#include <catch2/catch.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>

using namespace stewart::vision::targets;
using stewart::vision::Detections;
using stewart::vision::TargetDetection;

namespace {

struct Moving {
  int id;
  Eigen::Vector2d start, velocity;  // offset on the plate (px), unused
  double spin0, spin_rate;          // rad, rad/frame
  double scale;                     // px per mm
};

}  // namespace

TEST_CASE("tracking follows moving targets for 300 frames and agrees with full detection") {
  const RingCodebook book(14, RingScheme::Schneider);
  // Six targets (the paper's platform IDs 15–18 and two more) on a plate that
  // drifts, turns and tilts in front of the camera; each also spins in place.
  std::vector<Moving> ms = {{15, {-200, -100}, {0, 0}, 0.0, 0.010, 11}, {16, {0, -100}, {0, 0}, 1.0, -0.012, 9},
                            {17, {200, -100}, {0, 0}, 2.0, 0.006, 10},  {18, {-200, 100}, {0, 0}, 0.5, 0.015, 8},
                            {53, {0, 100}, {0, 0}, 1.5, -0.008, 12},    {56, {200, 100}, {0, 0}, 3.0, 0.02, 9}};
  TrackerOptions to;
  to.redetect_every = 30;
  TargetTracker tracker(to);
  RingTargetDetector full;
  double se = 0;
  int n = 0, jumps = 0, missing = 0;
  for (int f = 0; f < 300; ++f) {
    cv::Mat canvas = makeCanvas({640, 480}, 35.0);
    std::map<int, Eigen::Vector2d> truth;
    for (const Moving& m : ms) {
      const double turn = 0.15 * std::sin(0.02 * f);
      const Eigen::Vector2d plate(320 + 40 * std::sin(0.013 * f), 240 + 25 * std::sin(0.017 * f + 1));
      const Eigen::Vector2d c = plate + Eigen::Rotation2Dd(turn) * m.start;
      const double a = m.spin0 + f * m.spin_rate;
      Eigen::Matrix3d H = Eigen::Matrix3d::Identity();
      // A mild, changing affine squeeze plus a rotation and a translation.
      const double sq = 1.0 - 0.25 * std::sin(0.01 * f + m.id);
      H.topLeftCorner<2, 2>() << m.scale * std::cos(a), -m.scale * sq * std::sin(a), m.scale * std::sin(a),
          m.scale * sq * std::cos(a);
      H.block<2, 1>(0, 2) = c;
      paintRingTarget(canvas, ringTarget(book, m.id, 1.0), H, 220.0, 4);
      truth[m.id] = projectedCentre(H);
    }
    FinishOptions fo;
    fo.blur_sigma_px = 0.8;
    fo.noise_sigma = 2.0;
    fo.seed = static_cast<std::uint64_t>(f) + 1;
    const cv::Mat img = finishImage(canvas, fo);
    const Detections tracked = tracker.update(img);
    const Detections& det = full.detect(img);
    for (const Moving& m : ms) {
      const TargetDetection* t = nullptr;
      const TargetDetection* d = nullptr;
      for (const auto& x : tracked) if (x.id == m.id) t = &x;
      for (const auto& x : det) if (x.id == m.id) d = &x;
      if (!t) { ++missing; continue; }
      if ((t->centre - truth[m.id]).norm() > 1.0) ++jumps;
      if (d) { se += (t->centre - d->centre).squaredNorm(); ++n; }
    }
  }
  const double rms = std::sqrt(se / std::max(1, n));
  std::printf("\n  tracking 300 frames × %zu targets: missing %d, jumps %d, tracked−detected RMS %.4f px (%d pairs); "
              "counters: full %lld tracked %lld lost %lld recovered %lld\n",
              ms.size(), missing, jumps, rms, n, static_cast<long long>(tracker.counters().full_detections),
              static_cast<long long>(tracker.counters().tracked), static_cast<long long>(tracker.counters().lost),
              static_cast<long long>(tracker.counters().recovered));
  CHECK(missing == 0);
  CHECK(jumps == 0);
  CHECK(n >= 290 * static_cast<int>(ms.size()));
  CHECK(rms <= 0.05);
}

TEST_CASE("a target leaving the image is lost cleanly, re-detected on its return") {
  const RingCodebook book(14, RingScheme::Schneider);
  TrackerOptions to;
  to.redetect_every = 1000;  // only windowed recovery and the first full detection
  TargetTracker tracker(to);
  int seen_after = 0, seen_outside = 0;
  for (int f = 0; f < 60; ++f) {
    cv::Mat canvas = makeCanvas({320, 240}, 35.0);
    Eigen::Matrix3d H = Eigen::Matrix3d::Identity();
    H(0, 0) = H(1, 1) = 10.0;
    H(0, 2) = f < 20 ? 150 : (f < 40 ? 400 : 152);  // leaves the image, then comes back near its last place
    H(1, 2) = 120;
    paintRingTarget(canvas, ringTarget(book, 42, 1.0), H, 220.0, 4);
    const Detections& ds = tracker.update(finishImage(canvas, {0.7, 2.0, static_cast<std::uint64_t>(f + 1)}));
    if (f >= 20 && f < 40) seen_outside += static_cast<int>(ds.size());
    if (f >= 40) for (const auto& d : ds) seen_after += d.id == 42;
  }
  CHECK(seen_outside == 0);
  CHECK(seen_after == 20);
}

TEST_CASE("the four dots of ViSP-images/mire-2 are tracked through every frame") {
  const std::string dir = "/usr/share/visp-images-data/ViSP-images/mire-2/";
  if (!std::filesystem::exists(dir + "image.0001.pgm")) {
    WARN("visp-images-data is not installed: " << dir);
    return;
  }
  // Seeds from the first frame: the plain-dot detector finds the large central
  // disc and the four small dots around it.
  DetectorOptions dop;
  dop.decode = false;
  dop.polarity = Polarity::Light;
  dop.min_dot_diameter_px = 6;
  dop.max_dot_diameter_px = 100;
  RingTargetDetector finder(dop);
  const cv::Mat first = cv::imread(dir + "image.0001.pgm", cv::IMREAD_GRAYSCALE);
  REQUIRE_FALSE(first.empty());
  Detections dots = finder.detect(first);
  REQUIRE(dots.size() >= 5);
  std::sort(dots.begin(), dots.end(), [](const auto& a, const auto& b) { return a.semi_major > b.semi_major; });
  const Eigen::Vector2d hub = dots[0].centre;
  std::vector<TargetDetection> small(dots.begin() + 1, dots.end());
  std::sort(small.begin(), small.end(), [&](const auto& a, const auto& b) {
    return (a.centre - hub).norm() < (b.centre - hub).norm();
  });
  small.resize(4);
  TrackerOptions to;
  to.detector = dop;
  to.detector.max_dot_diameter_px = 40;
  TargetTracker tracker(to);
  for (int i = 0; i < 4; ++i) tracker.addDot(i + 1, small[static_cast<std::size_t>(i)], Polarity::Light);
  int frames = 0, complete = 0, refined = 0, outputs = 0;
  std::map<int, Eigen::Vector2d> last;
  double max_step = 0;
  for (int k = 1;; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "image.%04d.pgm", k);
    const cv::Mat img = cv::imread(dir + name, cv::IMREAD_GRAYSCALE);
    if (img.empty()) break;
    ++frames;
    const Detections& ds = tracker.update(img);
    if (ds.size() == 4) ++complete;
    for (const auto& d : ds) {
      ++outputs;
      refined += d.quality > 0;
      if (last.count(d.id)) max_step = std::max(max_step, (d.centre - last[d.id]).norm());
      last[d.id] = d.centre;
    }
    // the four tracks stay on four different dots
    for (std::size_t a = 0; a < ds.size(); ++a)
      for (std::size_t b = a + 1; b < ds.size(); ++b) CHECK((ds[a].centre - ds[b].centre).norm() > 10.0);
  }
  std::printf("\n  mire-2: %d frames, all four dots in %d, largest frame-to-frame step %.2f px, lost %lld, "
              "sub-pixel refined %d of %d\n", frames, complete, max_step, static_cast<long long>(tracker.counters().lost), refined, outputs);
  CHECK(frames > 100);
  CHECK(complete == frames);
}
