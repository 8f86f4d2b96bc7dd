// Latency percentiles without allocation (PX4-style perf counters): a fixed
// log-spaced histogram of microsecond values, filled by any thread with
// atomics and read-and-cleared once per status period.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>

namespace stewart::daemon {

struct LatencySummary {
  std::int64_t samples = 0;
  double p50_us = 0, p99_us = 0, max_us = 0;
};

class LatencyHistogram {
 public:
  /// Bucket k covers [g^k, g^(k+1)) µs with g = 1.02 (2 % resolution), 0 … ≈ 10 min.
  static constexpr int kBuckets = 1024;
  void add(std::int64_t us);
  /// Percentiles of the values added since the previous call; clears them.
  LatencySummary takeSummary();

 private:
  std::array<std::atomic<std::uint32_t>, kBuckets> bucket_{};
  std::atomic<std::int64_t> max_{0};
};

}  // namespace stewart::daemon
