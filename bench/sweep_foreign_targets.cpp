// [V3] foreign targets, the large sweep (the unit test test_targets_cross_n is its
// small, fixed sample): targets of N_true segments rendered at viewing angles
// 0–80° (plane normal vs line of sight, off-axis included; tests/vision/targets/
// sweep_view.hpp), dots 8–60 px, both polarities, both schemes, blur, noise and
// JPEG, detected with every other N_read (half of them 8 → 12, the case),
// polarity auto or the target's own, --min-dot-px 6. Counts the IDs returned: a
// ring that is physically an N_read ring too (ring_alias.hpp) may return only
// that code; anything else returned is a failure. Exit status 1 when any.
//   sweep_foreign_targets [renders=20000] [threads=2] [only=-1: one render, written to foreign_<i>.png]
#include "ring_alias.hpp"
#include "foreign_view.hpp"
#include "vision/targets/detector.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

using namespace stewart::vision::targets;

namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kViewEdges[] = {0, 45, 60, 66, 72, 76, 80.0001};
constexpr int kViewBins = 6;

struct Tally {
  std::array<int, kViewBins> views{}, returned{}, alias_views{}, alias_read{};
};

int viewBin(double deg) {
  for (int i = 0; i < kViewBins; ++i)
    if (deg < kViewEdges[i + 1]) return i;
  return kViewBins - 1;
}

// The table by scheme and N pair and by viewing angle; returns (renders, foreign IDs returned).
std::pair<int, int> printTable(const std::map<std::string, Tally>& tally) {
  std::printf("foreign targets: returned IDs / views (other codes), by viewing angle; [alias rings read as their "
              "identical code / alias views]\n%-18s", "scheme N -> N'");
  for (int b = 0; b < kViewBins; ++b) std::printf("  %4.0f-%-4.0f", kViewEdges[b], std::floor(kViewEdges[b + 1]));
  std::printf("\n");
  Tally all;
  for (const auto& [k, t] : tally) {
    std::printf("%-18s", k.c_str());
    for (int b = 0; b < kViewBins; ++b) {
      std::printf("  %3d/%-5d", t.returned[b], t.views[b]);
      all.views[b] += t.views[b]; all.returned[b] += t.returned[b];
      all.alias_views[b] += t.alias_views[b]; all.alias_read[b] += t.alias_read[b];
    }
    std::printf("\n");
  }
  std::printf("%-18s", "all");
  int total_views = 0, total_returned = 0;
  for (int b = 0; b < kViewBins; ++b) {
    std::printf("  %3d/%-5d", all.returned[b], all.views[b]);
    total_views += all.views[b] + all.alias_views[b];
    total_returned += all.returned[b];
  }
  std::printf("\n%-18s", "aliases");
  for (int b = 0; b < kViewBins; ++b) std::printf("  [%3d/%-4d]", all.alias_read[b], all.alias_views[b]);
  return {total_views, total_returned};
}

}  // namespace

int main(int argc, char** argv) {
  const int renders = argc > 1 ? std::atoi(argv[1]) : 20000;
  const int threads = argc > 2 ? std::atoi(argv[2]) : 2;
  const int only = argc > 3 ? std::atoi(argv[3]) : -1;  // one render, written to foreign_<i>.png
  const bool own = argc > 4 && std::string(argv[4]) == "own";  // read with the target's own N: decode rate
  std::map<std::string, Tally> tally;  // "scheme N_true->N_read"
  std::mutex mu;
  std::vector<std::string> failures;
  auto work = [&](int first) {
    std::map<std::string, Tally> local;
    std::vector<std::string> fails;
    for (int i = first; i < renders; i += threads) {
      if (only >= 0 && i != only) continue;
      const test::ForeignView f = test::foreignView(i, own);
      const RingScheme scheme = f.scheme;
      const int n_true = f.n_true, n_read = f.n_read;
      const test::SweepSpec& s = f.spec;
      const test::SweepView& v = f.view;
      const RingCodebook book(n_true, scheme), read_book(n_read, scheme);
      if (only >= 0) cv::imwrite("foreign_" + std::to_string(i) + ".png", v.image);
      if (only >= 0) {
        cv::Mat big;
        cv::resize(v.image, big, {}, 8, 8, cv::INTER_NEAREST);
        cv::imwrite("foreign_" + std::to_string(i) + "_x8.png", big);
      }
      DetectorOptions o;
      o.bits = n_read;
      o.scheme = scheme;
      o.min_dot_diameter_px = 6;
      o.polarity = f.polarity;
      RingTargetDetector det(o);
      const std::uint32_t seg = book.segmentsOf(book.codeOf(s.id).value());
      const bool alias = own || test::isGeometricAlias(seg, n_true, n_read);
      const std::uint32_t alias_code = own ? book.codeOf(s.id).value() : alias ? test::aliasCode(read_book, seg, n_true) : 0;
      char key[64];
      std::snprintf(key, sizeof key, "%-9s %2d -> %2d", toString(scheme), n_true, n_read);
      Tally& t = local[key];
      const int vb = viewBin(s.view_rad / kDeg);
      ++(alias ? t.alias_views : t.views)[vb];
      for (const auto& d : det.detect(v.image)) {
        if (alias && d.code == alias_code) { ++t.alias_read[vb]; continue; }
        ++t.returned[vb];
        char buf[300];
        std::snprintf(buf, sizeof buf, "render %d: %s N=%d ID %d (%s) read as N=%d ID %d, polarity %s, view %.1f deg, "
                      "off-axis %.1f, dot %.1f px, f %.0f, blur %.2f",
                      i, toString(scheme), n_true, s.id, s.light ? "light" : "dark", n_read, d.id,
                      toString(o.polarity), s.view_rad / kDeg, s.off_axis_rad / kDeg, v.dot_major_px, s.focal_px,
                      s.blur_sigma_px);
        fails.emplace_back(buf);
      }
    }
    std::lock_guard<std::mutex> lock(mu);
    for (const auto& [k, t] : local)
      for (int b = 0; b < kViewBins; ++b) {
        Tally& g = tally[k];
        g.views[b] += t.views[b]; g.returned[b] += t.returned[b];
        g.alias_views[b] += t.alias_views[b]; g.alias_read[b] += t.alias_read[b];
      }
    failures.insert(failures.end(), fails.begin(), fails.end());
  };
  std::vector<std::thread> pool;
  for (int k = 1; k < threads; ++k) pool.emplace_back(work, k);
  work(0);
  for (auto& th : pool) th.join();

  for (const auto& f : failures) std::printf("RETURNED %s\n", f.c_str());
  const auto [total_views, total_returned] = printTable(tally);
  std::printf("\n%d renders, %d foreign IDs returned\n", total_views, total_returned);
  return total_returned ? 1 : 0;
}
