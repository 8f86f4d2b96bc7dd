// [V1] benchmark: full-frame detection of 16 ring-coded targets in a 2048×1536
// grey image, and tracking mode (vpDot2 + sub-pixel refinement) per frame.
// Single thread. Prints median (and fastest) milliseconds and megapixels per second.
#include "vision/targets/detector.hpp"
#include "vision/targets/renderer.hpp"
#include "vision/targets/tracker.hpp"

#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

using namespace stewart::vision::targets;

namespace {

cv::Mat frame(double shift, std::uint64_t seed) {
  const RingCodebook book(14, RingScheme::Schneider);
  cv::Mat canvas = makeCanvas({2048, 1536}, 35.0);
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  K(0, 0) = K(1, 1) = 2400;
  K(0, 2) = 1023.5;
  K(1, 2) = 767.5;
  const int ids[16] = {15, 16, 17, 18, 36, 37, 38, 39, 53, 54, 55, 56, 100, 200, 300, 400};
  for (int i = 0; i < 16; ++i) {
    Eigen::Isometry3d c_T_t = Eigen::Isometry3d::Identity();
    c_T_t.linear() = (Eigen::AngleAxisd(0.3 + 0.03 * i, Eigen::Vector3d(1, 0.3, 0).normalized()) *
                      Eigen::AngleAxisd(0.4 * i, Eigen::Vector3d::UnitZ())).matrix();
    const double Z = 2.0 * 2400 * 1.0 / (20.0 + i * 0.7);  // dot 20–30 px
    c_T_t.translation() = Eigen::Vector3d(((i % 4) - 1.5) * 450 * Z / 2400 + shift * Z / 2400,
                                          ((i / 4) - 1.5) * 330 * Z / 2400, Z);
    paintRingTarget(canvas, ringTarget(book, ids[i], 1.0), homographyFromPose(K, c_T_t), 215.0, 4);
  }
  return finishImage(canvas, {0.8, 2.0, seed});
}

double g_min_ms = 0;  // fastest run of the last medianMs() call

template <class F>
double medianMs(int reps, F&& f) {
  std::vector<double> t;
  for (int i = 0; i < reps; ++i) {
    const auto a = std::chrono::steady_clock::now();
    f(i);
    t.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count());
  }
  std::sort(t.begin(), t.end());
  g_min_ms = t.front();
  return t[t.size() / 2];
}

}  // namespace

int main() {
  cv::setNumThreads(1);  // one core: no OpenCV worker threads
  std::vector<cv::Mat> frames;
  for (int i = 0; i < 10; ++i) frames.push_back(frame(0.3 * i, static_cast<std::uint64_t>(i) + 1));
  const double mp = frames[0].total() / 1e6;
  std::printf("bench_targets: %dx%d grey, 16 targets (N = 14, dot 20-30 px, tilt 17-43 deg), 1 thread\n",
              frames[0].cols, frames[0].rows);
  struct Run { double min_dot; Polarity pol; };
  for (const Run run : {Run{16, Polarity::Light}, Run{16, Polarity::Auto}, Run{9, Polarity::Light}, Run{9, Polarity::Auto}}) {
    const double min_dot = run.min_dot;
    DetectorOptions o;
    o.polarity = run.pol;
    o.min_dot_diameter_px = min_dot;
    o.max_dot_diameter_px = 60;
    RingTargetDetector det(o);
    std::size_t found = det.detect(frames[0]).size();
    const int candidates = det.rejects().candidates;
    cv::Mat empty = finishImage(makeCanvas(frames[0].size(), 35.0), {0.8, 2.0, 99});
    const double ms_empty = medianMs(10, [&](int) { det.detect(empty); });
    const double ms = medianMs(30, [&](int i) { found = std::min(found, det.detect(frames[i % 10]).size()); });
    const double ms_min = g_min_ms;
    std::printf("  full-frame detection, polarity %-5s, min dot %2.0f px (candidates at 1/%d): median %6.2f ms (min %6.2f)  %6.1f MP/s  "
                "found (min over runs) %zu of %d candidates; empty frame %.2f ms\n",
                toString(run.pol), min_dot, min_dot >= 14 ? 2 : 1, ms, ms_min, mp / (ms / 1e3), found, candidates, ms_empty);
  }
  TrackerOptions to;
  to.detector.min_dot_diameter_px = 16;
  to.detector.polarity = Polarity::Light;
  to.detector.max_dot_diameter_px = 60;
  to.redetect_every = 1 << 30;  // tracking only after the first frame
  TargetTracker tracker(to);
  tracker.update(frames[0]);
  std::size_t tracked = 16;
  const double ms = medianMs(200, [&](int i) { tracked = std::min(tracked, tracker.update(frames[(i + 1) % 10]).size()); });
  std::printf("  tracking mode (vpDot2 + sub-pixel refinement + ID re-read), per frame: median %6.3f ms (min %6.3f)  "
              "%6.1f MP/s  targets tracked (min) %zu\n",
              ms, g_min_ms, mp / (ms / 1e3), tracked);
  return 0;
}
