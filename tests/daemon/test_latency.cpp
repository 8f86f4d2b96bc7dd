// daemon/latency: percentiles within the histogram's 2 % resolution.
#include "daemon/latency.hpp"

#include <catch2/catch.hpp>

#include <random>

using namespace stewart::daemon;

TEST_CASE("p50 p99 and max of a known distribution and then cleared", "[daemon][latency]") {
  LatencyHistogram h;
  std::vector<std::int64_t> v;
  std::mt19937 rng(3);
  std::uniform_int_distribution<std::int64_t> d(1000, 20000);
  for (int i = 0; i < 10000; ++i) v.push_back(d(rng));
  for (auto x : v) h.add(x);
  std::sort(v.begin(), v.end());
  const LatencySummary s = h.takeSummary();
  CHECK(s.samples == 10000);
  CHECK(s.p50_us == Approx(static_cast<double>(v[4999])).epsilon(0.03));
  CHECK(s.p99_us == Approx(static_cast<double>(v[9899])).epsilon(0.03));
  CHECK(s.max_us == static_cast<double>(v.back()));
  CHECK(h.takeSummary().samples == 0);
}
