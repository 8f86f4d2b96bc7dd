// [V1]/[V3] benchmark: full-frame detection of ring-coded targets and tracking.
//  - 2048×1536 (3 MP) grey frames, 16 targets (N = 14, dots 20–30 px): one thread
//    (cv::setNumThreads(1)); median, p99 and fastest of the runs, per mode;
//  - 6000×4000 (24 MP) grey frames, 48 targets (dots 30–60 px): with --threads T
//    worker threads (default 2) through detectParallel(), and single-threaded;
//    decoding the 24 MP frame from PNG and JPEG (cv::imdecode) timed separately;
//  - tracking mode (vpDot2 + sub-pixel refinement + ID re-read) per 3 MP frame.
// Usage: bench_targets [--only3mp] [--threads T]
#include "vision/targets/detector.hpp"
#include "vision/targets/parallel_detect.hpp"
#include "vision/targets/renderer.hpp"
#include "vision/targets/tracker.hpp"

#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <ctime>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

using namespace stewart::vision::targets;

namespace {

cv::Mat frame(cv::Size size, int n_targets, double dot0, double dot1, double focal, double shift, std::uint64_t seed) {
  const RingCodebook book(14, RingScheme::Schneider);
  cv::Mat canvas = makeCanvas(size, 35.0);
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  K(0, 0) = K(1, 1) = focal;
  K(0, 2) = 0.5 * (size.width - 1);
  K(1, 2) = 0.5 * (size.height - 1);
  const int cols = n_targets <= 16 ? 4 : 8, rows = (n_targets + cols - 1) / cols;
  const double pitch_x = 0.9 * size.width / cols, pitch_y = 0.9 * size.height / rows;
  for (int i = 0; i < n_targets; ++i) {
    Eigen::Isometry3d c_T_t = Eigen::Isometry3d::Identity();
    c_T_t.linear() = (Eigen::AngleAxisd(0.3 + 0.03 * (i % 16), Eigen::Vector3d(1, 0.3, 0).normalized()) *
                      Eigen::AngleAxisd(0.4 * i, Eigen::Vector3d::UnitZ())).matrix();
    const double Z = 2.0 * focal * 1.0 / (dot0 + (dot1 - dot0) * (i % 16) / 15.0);
    c_T_t.translation() = Eigen::Vector3d(((i % cols) - 0.5 * (cols - 1)) * pitch_x * Z / focal + shift * Z / focal,
                                          ((i / cols) - 0.5 * (rows - 1)) * pitch_y * Z / focal, Z);
    paintRingTarget(canvas, ringTarget(book, 15 + 7 * i, 1.0), homographyFromPose(K, c_T_t), 215.0, 4);
  }
  return finishImage(canvas, {0.8, 2.0, seed});
}

struct Stats {
  double median = 0, p99 = 0, min = 0;  ///< wall clock, ms
  double cpu_median = 0, cpu_p99 = 0;   ///< CPU time of the calling thread, ms (immune to being descheduled on a shared machine)
};

double threadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

template <class F>
Stats timeMs(int reps, F&& f) {
  std::vector<double> t, c;
  for (int i = 0; i < reps; ++i) {
    const double c0 = threadCpuMs();
    const auto a = std::chrono::steady_clock::now();
    f(i);
    t.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count());
    c.push_back(threadCpuMs() - c0);
  }
  std::sort(t.begin(), t.end());
  std::sort(c.begin(), c.end());
  const std::size_t p99 = std::min(t.size() - 1, static_cast<std::size_t>(std::ceil(0.99 * t.size())) - 1);
  return {t[t.size() / 2], t[p99], t.front(), c[c.size() / 2], c[p99]};
}

}  // namespace

int main(int argc, char** argv) {
  bool only3mp = false;
  int threads = 2;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--only3mp")) only3mp = true;
    else if (!std::strcmp(argv[i], "--threads") && i + 1 < argc) threads = std::max(1, std::atoi(argv[++i]));
  }
  cv::setNumThreads(1);  // one core: no OpenCV worker threads
  std::vector<cv::Mat> frames;
  for (int i = 0; i < 10; ++i)
    frames.push_back(frame({2048, 1536}, 16, 20, 30, 2400, 0.3 * i, static_cast<std::uint64_t>(i) + 1));
  const double mp = frames[0].total() / 1e6;
  std::printf("bench_targets: %dx%d grey, 16 targets (N = 14, dot 20-30 px, tilt 17-43 deg), 1 thread, 100 runs per mode\n",
              frames[0].cols, frames[0].rows);
  struct Run { double min_dot; Polarity pol; };
  const double def_min = DetectorOptions{}.min_dot_diameter_px;
  for (const Run run : {Run{16, Polarity::Light}, Run{16, Polarity::Auto}, Run{def_min, Polarity::Light},
                        Run{def_min, Polarity::Auto}}) {
    DetectorOptions o;
    o.polarity = run.pol;
    o.min_dot_diameter_px = run.min_dot;
    o.max_dot_diameter_px = 60;
    RingTargetDetector det(o);
    std::size_t found = det.detect(frames[0]).size();
    const int candidates = det.rejects().candidates;
    const RejectCounts rc = det.rejects();
    const cv::Mat empty = finishImage(makeCanvas(frames[0].size(), 35.0), {0.8, 2.0, 99});
    const Stats e = timeMs(20, [&](int) { det.detect(empty); });
    const Stats s = timeMs(100, [&](int i) { found = std::min(found, det.detect(frames[i % 10]).size()); });
    std::printf("  3 MP, polarity %-5s, min dot %2.0f px: wall median %6.2f ms, p99 %6.2f, min %6.2f; CPU median %6.2f ms, "
                "p99 %6.2f  (%6.1f MP/s)  found (min) %zu of %d candidates; empty frame CPU median %.2f ms\n",
                toString(run.pol), run.min_dot, s.median, s.p99, s.min, s.cpu_median, s.cpu_p99,
                mp / (s.cpu_median / 1e3), found, candidates, e.cpu_median);
    std::printf("    rejected: border %d, contrast %d, gap %d, edge fit %d, ring %d, ambiguous %d, geometry %d, "
                "same target %d\n",
                rc.border, rc.contrast, rc.gap, rc.edge_fit, rc.ring, rc.ambiguous, rc.geometry, rc.duplicate);
  }
  {
    TrackerOptions to;
    to.detector.min_dot_diameter_px = 16;
    to.detector.polarity = Polarity::Light;
    to.detector.max_dot_diameter_px = 60;
    to.redetect_every = 1 << 30;  // tracking only after the first frame
    TargetTracker tracker(to);
    tracker.update(frames[0]);
    std::size_t tracked = 16;
    const Stats s = timeMs(200, [&](int i) { tracked = std::min(tracked, tracker.update(frames[(i + 1) % 10]).size()); });
    std::printf("  tracking mode (vpDot2 + refinement + ID re-read), 3 MP: wall median %6.3f ms, p99 %6.3f, min %6.3f; "
                "CPU median %6.3f  tracked (min) %zu\n",
                s.median, s.p99, s.min, s.cpu_median, tracked);
  }
  if (only3mp) return 0;
  std::vector<cv::Mat> big;
  for (int i = 0; i < 3; ++i) big.push_back(frame({6000, 4000}, 48, 30, 60, 6000, 0.5 * i, 100 + static_cast<std::uint64_t>(i)));
  std::vector<unsigned char> png, jpg;
  cv::imencode(".png", big[0], png);
  cv::imencode(".jpg", big[0], jpg, {cv::IMWRITE_JPEG_QUALITY, 92});
  const Stats dpng = timeMs(5, [&](int) { cv::imdecode(png, cv::IMREAD_GRAYSCALE); });
  const Stats djpg = timeMs(5, [&](int) { cv::imdecode(jpg, cv::IMREAD_GRAYSCALE); });
  std::printf("bench_targets: 6000x4000 grey (24 MP), 48 targets (N = 14, dot 30-60 px); image decode (not in the "
              "detection figures): PNG %.1f ms, JPEG %.1f ms (CPU median of 5, 1 thread)\n",
              dpng.cpu_median, djpg.cpu_median);
  DetectorOptions o;
  o.polarity = Polarity::Light;
  o.min_dot_diameter_px = 16;
  o.max_dot_diameter_px = 120;
  for (const int t : {1, threads}) {
    ParallelRingDetector pd(o, t);
    std::size_t found = pd.detect(big[0]).size();
    const Stats s = timeMs(20, [&](int i) { found = std::min(found, pd.detect(big[i % 3]).size()); });
    std::printf("  24 MP, polarity light, min dot 16 px, %d thread%s: wall median %6.2f ms, p99 %6.2f, min %6.2f%s  "
                "found (min) %zu\n",
                t, t > 1 ? "s" : "", s.median, s.p99, s.min,
                t == 1 ? (" (CPU median " + std::to_string(s.cpu_median) + " ms)").c_str() : "", found);
    if (threads == 1) break;
  }
  return 0;
}
