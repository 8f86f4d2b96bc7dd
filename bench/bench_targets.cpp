// [V1]/[V3] benchmark: full-frame detection of ring-coded targets and tracking.
//  - 2048×1536 (3 MP) grey frames, 16 targets (N = 14, dots 20–30 px): one thread
//    (cv::setNumThreads(1)); median, p99 and fastest of the runs, per mode;
//  - 6000×4000 (24 MP) grey frames, 48 targets (dots 30–60 px): with --threads T
//    worker threads (default 2) through detectParallel(), and single-threaded;
//    decoding the 24 MP frame from PNG and JPEG (cv::imdecode) timed separately;
//  - tracking mode (vpDot2 + sub-pixel refinement + ID re-read) per 3 MP frame.
// Usage: bench_targets [--only3mp] [--only24mp] [--mode light16|auto16|light9|auto9] [--reps R] [--threads T]
//  (--mode runs that 3 MP mode only, R times: for profiling with perf record.)
#include "vision/targets/detector.hpp"
#include "vision/targets/parallel_detect.hpp"
#include "vision/targets/renderer.hpp"
#include "vision/targets/tracker.hpp"

#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>

#include <sys/resource.h>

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
  double proc_median = 0, proc_p99 = 0; ///< CPU time of the whole process (all threads), ms
};

double threadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

double processCpuMs() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return (u.ru_utime.tv_sec + u.ru_stime.tv_sec) * 1e3 + (u.ru_utime.tv_usec + u.ru_stime.tv_usec) * 1e-3;
}

template <class F>
Stats timeMs(int reps, F&& f) {
  std::vector<double> t, c, pc;
  for (int i = 0; i < reps; ++i) {
    const double c0 = threadCpuMs(), p0 = processCpuMs();
    const auto a = std::chrono::steady_clock::now();
    f(i);
    t.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count());
    c.push_back(threadCpuMs() - c0);
    pc.push_back(processCpuMs() - p0);
  }
  std::sort(t.begin(), t.end());
  std::sort(c.begin(), c.end());
  std::sort(pc.begin(), pc.end());
  const std::size_t p99 = std::min(t.size() - 1, static_cast<std::size_t>(std::ceil(0.99 * t.size())) - 1);
  return {t[t.size() / 2], t[p99], t.front(), c[c.size() / 2], c[p99], pc[pc.size() / 2], pc[p99]};
}

// The machine's load average (/proc/loadavg: 1, 5, 15 min), to be quoted with the figures.
void printLoad(const char* when) {
  double l1 = -1, l5 = -1, l15 = -1;
  if (std::FILE* f = std::fopen("/proc/loadavg", "r")) {
    if (std::fscanf(f, "%lf %lf %lf", &l1, &l5, &l15) != 3) l1 = l5 = l15 = -1;
    std::fclose(f);
  }
  std::printf("bench_targets: load average at the %s: %.2f %.2f %.2f (1, 5, 15 min)\n", when, l1, l5, l15);
}

void run3mp(const std::string& mode, int reps);
void run24mp(int threads);

}  // namespace

int main(int argc, char** argv) {
  bool only3mp = false, only24mp = false;
  int threads = 2, reps = 100;
  std::string mode;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--only3mp")) only3mp = true;
    else if (!std::strcmp(argv[i], "--only24mp")) only24mp = true;
    else if (!std::strcmp(argv[i], "--threads") && i + 1 < argc) threads = std::max(1, std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--reps") && i + 1 < argc) reps = std::max(1, std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--mode") && i + 1 < argc) mode = argv[++i];
    else {
      std::fprintf(stderr, "bench_targets: unknown argument '%s'; usage: bench_targets [--only3mp] [--only24mp] "
                   "[--mode light16|auto16|light9|auto9] [--reps R] [--threads T]\n", argv[i]);
      return 2;
    }
  }
  if (!mode.empty()) only3mp = true;
  cv::setNumThreads(1);  // one core: no OpenCV worker threads
  printLoad("start");
  if (!only24mp) run3mp(mode, reps);
  if (!only3mp) run24mp(threads);
  printLoad("end");
  return 0;
}

namespace {

void run3mp(const std::string& mode, int reps) {
  std::vector<cv::Mat> frames;
  for (int i = 0; i < 10; ++i)
    frames.push_back(frame({2048, 1536}, 16, 20, 30, 2400, 0.3 * i, static_cast<std::uint64_t>(i) + 1));
  const double mp = frames[0].total() / 1e6;
  std::printf("bench_targets: %dx%d grey, 16 targets (N = 14, dot 20-30 px, tilt 17-43 deg), 1 thread, %d runs per mode\n",
              frames[0].cols, frames[0].rows, reps);
  struct Run { double min_dot; Polarity pol; const char* name; };
  const double def_min = DetectorOptions{}.min_dot_diameter_px;
  for (const Run run : {Run{16, Polarity::Light, "light16"}, Run{16, Polarity::Auto, "auto16"},
                        Run{def_min, Polarity::Light, "light9"}, Run{def_min, Polarity::Auto, "auto9"}}) {
    if (!mode.empty() && mode != run.name) continue;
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
    const Stats s = timeMs(reps, [&](int i) { found = std::min(found, det.detect(frames[i % 10]).size()); });
    std::printf("  3 MP, polarity %-5s, min dot %2.0f px: wall median %6.2f ms, p99 %6.2f, min %6.2f; CPU median %6.2f ms, "
                "p99 %6.2f  (%6.1f MP/s)  found (min) %zu of %d candidates; empty frame CPU median %.2f ms\n",
                toString(run.pol), run.min_dot, s.median, s.p99, s.min, s.cpu_median, s.cpu_p99,
                mp / (s.cpu_median / 1e3), found, candidates, e.cpu_median);
    std::printf("    rejected: border %d, contrast %d, gap %d, edge fit %d, ring %d, ambiguous %d, geometry %d, "
                "same target %d, ring pieces not refined %d\n",
                rc.border, rc.contrast, rc.gap, rc.edge_fit, rc.ring, rc.ambiguous, rc.geometry, rc.duplicate,
                rc.ring_piece);
  }
  if (!mode.empty()) return;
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
}

void run24mp(int threads) {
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
    std::printf("  24 MP, polarity light, min dot 16 px, %d thread%s: wall median %6.2f ms, p99 %6.2f, min %6.2f; "
                "CPU (all threads) median %6.2f ms, p99 %6.2f; calling thread CPU median %6.2f  found (min) %zu\n",
                t, t > 1 ? "s" : "", s.median, s.p99, s.min, s.proc_median, s.proc_p99, s.cpu_median, found);
    if (threads == 1) break;
  }
}

}  // namespace

