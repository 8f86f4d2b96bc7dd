#include "daemon/latency.hpp"

#include <algorithm>
#include <cmath>

namespace stewart::daemon {

namespace {
constexpr double kGrowth = 1.02;
const double kLogGrowth = std::log(kGrowth);

int bucketOf(std::int64_t us) {
  if (us < 1) return 0;
  const int k = static_cast<int>(std::log(static_cast<double>(us)) / kLogGrowth);
  return std::clamp(k, 0, LatencyHistogram::kBuckets - 1);
}
/// Geometric middle of bucket k.
double valueOf(int k) { return std::pow(kGrowth, k + 0.5); }
}  // namespace

void LatencyHistogram::add(std::int64_t us) {
  bucket_[static_cast<std::size_t>(bucketOf(us))].fetch_add(1, std::memory_order_relaxed);
  std::int64_t prev = max_.load(std::memory_order_relaxed);
  while (us > prev && !max_.compare_exchange_weak(prev, us, std::memory_order_relaxed)) {
  }
}

LatencySummary LatencyHistogram::takeSummary() {
  std::array<std::uint32_t, kBuckets> counts{};
  std::int64_t total = 0;
  for (int k = 0; k < kBuckets; ++k) {
    counts[static_cast<std::size_t>(k)] = bucket_[static_cast<std::size_t>(k)].exchange(0, std::memory_order_relaxed);
    total += counts[static_cast<std::size_t>(k)];
  }
  LatencySummary s;
  s.samples = total;
  s.max_us = static_cast<double>(max_.exchange(0, std::memory_order_relaxed));
  if (total == 0) return s;
  const auto percentile = [&](double p) {
    const auto rank = static_cast<std::int64_t>(std::ceil(p * static_cast<double>(total)));
    std::int64_t seen = 0;
    for (int k = 0; k < kBuckets; ++k) {
      seen += counts[static_cast<std::size_t>(k)];
      if (seen >= rank) return std::min(valueOf(k), s.max_us > 0 ? s.max_us : valueOf(k));
    }
    return s.max_us;
  };
  s.p50_us = percentile(0.50);
  s.p99_us = percentile(0.99);
  return s;
}

}  // namespace stewart::daemon
