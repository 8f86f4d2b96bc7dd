// [V3] item 4: the replay's log reader, mapped vs LCM's own (lcm_eventlog_read_next_event), on one log.
//   bench_log_reader LOG [--repeat N]
// Per reader: ms per event and GB/s, once reading only the events (what a tracked pair costs: most of
// its pixels are never touched) and once touching one byte of every 4 KiB page of the data (what a
// full detection of the pair reads at the least).
#include "daemon/log_reader.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

using stewart::daemon::LogReader;

namespace {

struct Run {
  double seconds = 0;
  long events = 0, bytes = 0;
  unsigned sum = 0;
};

Run readLog(const std::string& path, LogReader::Source source, bool touch) {
  const auto t0 = std::chrono::steady_clock::now();
  LogReader r(path, 4, source);
  Run out;
  if (!r.good()) return out;
  while (const lcm::LogEvent* e = r.next()) {
    ++out.events;
    out.bytes += e->datalen;
    if (touch) {
      const auto* p = static_cast<const unsigned char*>(e->data);
      for (std::int32_t i = 0; i < e->datalen; i += 4096) out.sum += p[i];
    }
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_log_reader LOG [--repeat N]\n");
    return 2;
  }
  const std::string path = argv[1];
  const int repeat = argc >= 4 && std::strcmp(argv[2], "--repeat") == 0 ? std::max(1, std::atoi(argv[3])) : 3;
  for (const bool touch : {false, true}) {
    for (const auto source : {LogReader::Source::Lcm, LogReader::Source::Auto}) {
      std::vector<double> s;
      Run r;
      for (int k = 0; k < repeat; ++k) {
        r = readLog(path, source, touch);
        s.push_back(r.seconds);
      }
      std::sort(s.begin(), s.end());
      const double med = s[s.size() / 2];
      std::printf("%-6s %-18s %ld events, %.2f GB: median %.3f s = %.3f ms per event, %.2f GB/s (min %.3f s) [%u]\n",
                  source == LogReader::Source::Lcm ? "lcm" : "mapped", touch ? "one byte per page" : "events only",
                  r.events, r.bytes * 1e-9, med, 1e3 * med / std::max(r.events, 1L), r.bytes * 1e-9 / med, s.front(),
                  r.sum);
    }
  }
  return 0;
}
