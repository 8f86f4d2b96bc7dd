// [V3] acceptance: decoding over viewing angles 0–72° (plane normal vs the line
// of sight, off-axis included; sweep_view.hpp), imaged dots 10–40 px (major
// axis), both polarities, N = 8…16, both schemes, wide-angle (f = 900 px, off-axis
// up to 33.7°) and normal (f = 2400 px, up to 28°) lenses, blur σ 0.4–0.9 px,
// noise σ 2 grey at contrast 170. Default detector options.
#include "sweep_view.hpp"
#include "vision/targets/detector.hpp"

#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

using namespace stewart::vision::targets;

namespace {

struct Outcome {
  int view_bin = 0, dot_bin = 0;
  bool decoded = false;
  int wrong = 0;
  double err2 = 0;
  RejectCounts rejects;  ///< of the detector on this render (why a target was missed)
  std::string wrong_what;
  double view_deg = 0, dot_px = 0;
};

constexpr double kDeg = M_PI / 180.0;
constexpr int kViewBins = 5, kDotBins = 4;
const double kViewEdges[kViewBins + 1] = {0, 30, 45, 60, 66, 72.0001};
const double kDotEdges[kDotBins + 1] = {10, 12, 16, 24, 40.0001};

int binOf(const double* edges, int n, double v) {
  for (int i = 0; i < n; ++i)
    if (v < edges[i + 1]) return i;
  return n - 1;
}

}  // namespace

// Renders and detects; dot major axis log-uniform in [dot0, dot1], viewing angle
// uniform in [0, 60°] for the first 60 % of the renders and in [60°, view1] for the rest
// (all in [0, view1] when view1 <= 60°). min_dot: DetectorOptions::min_dot_diameter_px (0: default).
std::vector<Outcome> sweep(int kRenders, double dot0, double dot1, double view1, double min_dot) {
  std::vector<Outcome> out(kRenders);
  auto work = [&](int first, int step) {
    std::vector<RingCodebook> books;
    std::vector<RingTargetDetector> dets;
    for (const RingScheme sc : {RingScheme::Schneider, RingScheme::CctDecode})
      for (const int n : {8, 10, 12, 14, 16}) {
        books.emplace_back(n, sc);
        DetectorOptions o;
        if (min_dot > 0) o.min_dot_diameter_px = min_dot;
        o.bits = n;
        o.scheme = sc;
        dets.emplace_back(o);
      }
    for (int i = first; i < kRenders; i += step) {
      std::mt19937_64 rng(7000003ULL * static_cast<unsigned>(i) + 29);
      std::uniform_real_distribution<double> U(0.0, 1.0);
      const int k = i % 10;  // scheme × N
      const RingCodebook& book = books[static_cast<std::size_t>(k)];
      test::SweepSpec s;
      s.id = book.ids()[static_cast<std::size_t>(U(rng) * book.size())];
      s.light = (i / 10) % 2 == 0;
      s.view_rad = (view1 <= 60 ? view1 * U(rng) : i < 0.6 * kRenders ? 60.0 * U(rng) : 60.0 + (view1 - 60) * U(rng)) * kDeg;
      s.focal_px = (i / 20) % 2 ? 900 : 2400;
      const double max_off = s.focal_px < 1000 ? std::atan(600.0 / 900.0) : std::atan(1280.0 / 2400.0);
      s.off_axis_rad = std::atan(std::sqrt(U(rng)) * std::tan(max_off));
      s.dot_major_px = dot0 * std::pow(dot1 / dot0, U(rng));
      s.blur_sigma_px = 0.4 + 0.5 * U(rng);
      s.seed = static_cast<std::uint64_t>(i) + 1;
      const test::SweepView v = test::renderSweepView(book, s);
      Outcome& o = out[static_cast<std::size_t>(i)];
      o.view_bin = binOf(kViewEdges, kViewBins, s.view_rad / kDeg);
      o.view_deg = s.view_rad / kDeg;
      o.dot_px = v.dot_major_px;
      o.dot_bin = binOf(kDotEdges, kDotBins, v.dot_major_px);
      RingTargetDetector& det = dets[static_cast<std::size_t>(k)];
      for (const auto& d : det.detect(v.image)) {
        if (d.id == s.id && !o.decoded && (d.centre - v.true_centre).norm() < 1.0) {
          o.decoded = true;
          o.err2 = (d.centre - v.true_centre).squaredNorm();
        } else {
          ++o.wrong;
          char buf[240];
          std::snprintf(buf, sizeof buf, "render %d: N=%d %s ID %d, view %.1f deg, off-axis %.1f, dot %.1f px, f %.0f: "
                        "detection ID %d at %.2f px from the centre",
                        i, book.bits(), toString(book.scheme()), s.id, s.view_rad / kDeg, s.off_axis_rad / kDeg,
                        v.dot_major_px, s.focal_px, d.id, (d.centre - v.true_centre).norm());
          o.wrong_what = buf;
        }
      }
      o.rejects = det.rejects();
    }
  };
  std::thread t1(work, 0, 2);
  work(1, 2);
  t1.join();

  for (const Outcome& o : out)
    if (o.wrong) std::printf("  WRONG %s\n", o.wrong_what.c_str());
  return out;
}

TEST_CASE("decoding to 72 deg viewing angle, dots 10-40 px, N = 8..16, both polarities and schemes") {
  const int kRenders = std::getenv("STEWART_SWEEP_RENDERS") ? std::atoi(std::getenv("STEWART_SWEEP_RENDERS")) : 6000;  // 60 % at 0–60°, 40 % at 60–72°
  const std::vector<Outcome> out = sweep(kRenders, 10, 40, 72, 0);
  std::array<std::array<int, kDotBins>, kViewBins> n{}, dec{};
  std::array<double, kDotBins> se{};
  std::array<int, kDotBins> ne{};
  int wrong = 0;
  for (const Outcome& o : out) {
    ++n[o.view_bin][o.dot_bin];
    dec[o.view_bin][o.dot_bin] += o.decoded;
    wrong += o.wrong;
    if (o.decoded && o.view_bin < 3) {
      se[o.dot_bin] += o.err2;
      ++ne[o.dot_bin];
    }
  }
  std::printf("\n  viewing angle  |  decoded %% (renders) by imaged dot major axis, px\n");
  std::printf("                 |      10-12      12-16      16-24      24-40\n");
  for (int vb = 0; vb < kViewBins; ++vb) {
    std::printf("  %5.0f-%-5.0f deg |", kViewEdges[vb], std::floor(kViewEdges[vb + 1]));
    for (int db = 0; db < kDotBins; ++db)
      std::printf(" %6.2f (%3d)", n[vb][db] ? 100.0 * dec[vb][db] / n[vb][db] : 0.0, n[vb][db]);
    std::printf("\n");
  }
  // Why the missed ones were missed (rejections counted over their candidates).
  RejectCounts miss;
  int missed = 0;
  for (const Outcome& o : out) {
    if (o.decoded) continue;
    ++missed;
    const RejectCounts& r = o.rejects;
    miss.candidates += r.candidates; miss.border += r.border; miss.contrast += r.contrast;
    miss.edge_fit += r.edge_fit; miss.gap += r.gap; miss.ring += r.ring; miss.ambiguous += r.ambiguous;
    miss.invalid_code += r.invalid_code; miss.geometry += r.geometry;
  }
  std::printf("  %d missed; their candidates' rejections: candidates %d, border %d, contrast %d, edge fit %d, gap %d, "
              "ring %d, ambiguous %d, invalid code %d, geometry %d\n",
              missed, miss.candidates, miss.border, miss.contrast, miss.edge_fit, miss.gap, miss.ring, miss.ambiguous,
              miss.invalid_code, miss.geometry);
  auto rate = [&](int v0, int v1, int d0) {
    int a = 0, b = 0;
    for (int vb = v0; vb < v1; ++vb)
      for (int db = d0; db < kDotBins; ++db) {
        a += dec[vb][db];
        b += n[vb][db];
      }
    return std::pair{100.0 * a / std::max(1, b), b};
  };
  const auto [r60_all, n60_all] = rate(0, 3, 0);
  const auto [r60, n60] = rate(0, 3, 1);
  const auto [r72, n72] = rate(3, 5, 1);
  const auto [r72_all, n72_all] = rate(3, 5, 0);
  std::printf("  <= 60 deg: %.2f %% of %d (dots >= 12 px), %.2f %% of %d (all)\n", r60, n60, r60_all, n60_all);
  std::printf("  60-72 deg: %.2f %% of %d (dots >= 12 px), %.2f %% of %d (all)\n", r72, n72, r72_all, n72_all);
  std::printf("  centre RMS at <= 60 deg by dot bin: %.4f %.4f %.4f %.4f px; wrong IDs or false detections: %d\n",
              std::sqrt(se[0] / std::max(1, ne[0])), std::sqrt(se[1] / std::max(1, ne[1])),
              std::sqrt(se[2] / std::max(1, ne[2])), std::sqrt(se[3] / std::max(1, ne[3])), wrong);
  CHECK(wrong == 0);
  CHECK(r60 >= 99.5);
  CHECK(r72 >= 95.0);
}

TEST_CASE("small dots: decoding of 6-12 px dots at --min-dot-px 5 (how the default was chosen)") {
  const int kRenders = std::getenv("STEWART_SWEEP_RENDERS") ? std::atoi(std::getenv("STEWART_SWEEP_RENDERS")) : 3000;
  const std::vector<Outcome> out = sweep(kRenders, 6, 12, 60, 5);
  const double edges[] = {6, 7, 8, 9, 10, 12.0001};
  int n[2][5] = {}, dec[2][5] = {}, wrong = 0;
  for (const Outcome& o : out) {
    const int vb = o.view_deg < 45 ? 0 : 1, db = binOf(edges, 5, o.dot_px);
    ++n[vb][db];
    dec[vb][db] += o.decoded;
    wrong += o.wrong;
  }
  std::printf("\n  small dots (min dot 5 px)  |  decoded %% (renders) by imaged dot major axis, px\n");
  std::printf("                             |        6-7        7-8        8-9       9-10      10-12\n");
  for (int vb = 0; vb < 2; ++vb) {
    std::printf("  %-26s |", vb ? "viewing angle 45-60 deg" : "viewing angle 0-45 deg");
    for (int db = 0; db < 5; ++db) std::printf(" %6.2f (%3d)", n[vb][db] ? 100.0 * dec[vb][db] / n[vb][db] : 0.0, n[vb][db]);
    std::printf("\n");
  }
  std::printf("  wrong IDs or false detections: %d\n", wrong);
  CHECK(wrong == 0);
}

TEST_CASE("close-ups: 40-100 px dots to 72 deg, where the ring is far from affine") {
  const int kRenders = std::getenv("STEWART_SWEEP_RENDERS") ? std::atoi(std::getenv("STEWART_SWEEP_RENDERS")) / 3 : 1000;
  const std::vector<Outcome> out = sweep(kRenders, 40, 100, 72, 0);
  int n[2] = {}, dec[2] = {}, wrong = 0;
  for (const Outcome& o : out) {
    const int vb = o.view_deg < 60 ? 0 : 1;
    ++n[vb];
    dec[vb] += o.decoded;
    wrong += o.wrong;
  }
  std::printf("\n  close-ups (dots 40-100 px): <= 60 deg %.2f %% of %d, 60-72 deg %.2f %% of %d, wrong %d\n",
              100.0 * dec[0] / std::max(1, n[0]), n[0], 100.0 * dec[1] / std::max(1, n[1]), n[1], wrong);
  CHECK(wrong == 0);
  CHECK(dec[0] >= 0.995 * n[0]);
  CHECK(dec[1] >= 0.95 * n[1]);
}
