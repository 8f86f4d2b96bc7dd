#include "vision/targets/parallel_detect.hpp"

#include <algorithm>
#include <cmath>
#include <thread>

namespace stewart::vision::targets {

ParallelRingDetector::ParallelRingDetector(const DetectorOptions& options, int threads)
    : main_(std::make_unique<RingTargetDetector>(options)) {
  for (int i = 0; i < std::max(1, threads); ++i) workers_.push_back(std::make_unique<RingTargetDetector>(options));
  found_.resize(workers_.size());
}

const Detections& ParallelRingDetector::detect(const cv::Mat& grey) {
  const int n = static_cast<int>(workers_.size());
  // Overlap: a whole target of the largest dot (border margin 3.65 r, r ≤ 0.6·max
  // diameter), plus half the candidate stage's box-mean window (1.25 max diameters)
  // and its reduction blocks: a target owned by a strip (dot centre in its core rows)
  // then sees the same threshold, candidates and pixels as on the whole frame.
  const double dmax = main_->options().max_dot_diameter_px;
  const int overlap = static_cast<int>(std::ceil((3.65 * 0.6 + 1.25) * dmax)) + 32;
  const int strip = (grey.rows + n - 1) / n;
  if (n == 1 || strip < 2 * overlap || grey.empty()) {
    const Detections& d = main_->detect(grey);
    rejects_ = main_->rejects();
    return d;
  }
  auto run = [&](int k) {
    // Strip edges on multiples of 16 rows: the candidate stage's reductions (2× and
    // the box mean's up to 8×) then see the same pixel blocks as on the whole frame.
    const int y0 = std::max(0, k * strip - overlap) / 16 * 16;
    const int y1 = std::min(grey.rows, ((k + 1) * strip + overlap + 15) / 16 * 16);
    found_[static_cast<std::size_t>(k)].clear();
    workers_[static_cast<std::size_t>(k)]->clearRejects();
    workers_[static_cast<std::size_t>(k)]->collect(grey, cv::Rect(0, y0, grey.cols, y1 - y0),
                                                   found_[static_cast<std::size_t>(k)]);
  };
  std::vector<std::thread> pool;
  for (int k = 1; k < n; ++k) pool.emplace_back(run, k);
  run(0);
  for (std::thread& t : pool) t.join();
  all_.clear();
  rejects_ = RejectCounts{};
  for (int k = 0; k < n; ++k) {
    // Each target from the strip that owns it (the others may see it near their edge).
    const double c0 = k * strip, c1 = k + 1 == n ? grey.rows : (k + 1) * strip;
    for (const TargetDetection& d : found_[static_cast<std::size_t>(k)])
      if (d.ellipse_centre.y() >= c0 && d.ellipse_centre.y() < c1) all_.push_back(d);
    const RejectCounts& r = workers_[static_cast<std::size_t>(k)]->rejects();
    rejects_.candidates += r.candidates; rejects_.border += r.border; rejects_.contrast += r.contrast;
    rejects_.edge_fit += r.edge_fit; rejects_.gap += r.gap; rejects_.ring += r.ring; rejects_.ambiguous += r.ambiguous;
    rejects_.invalid_code += r.invalid_code; rejects_.geometry += r.geometry;
    rejects_.ring_piece += r.ring_piece;
    rejects_.dot_fit_fallbacks += r.dot_fit_fallbacks;
  }
  main_->clearRejects();
  const Detections& out = main_->resolve(all_);
  rejects_.duplicate += main_->rejects().duplicate;  // includes the same target found in two strips
  rejects_.overlap += main_->rejects().overlap;
  rejects_.duplicate_id += main_->rejects().duplicate_id;
  return out;
}

}  // namespace stewart::vision::targets
