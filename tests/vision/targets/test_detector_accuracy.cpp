// [V1] acceptance 1: decode rate, wrong IDs and centre accuracy over 5000
// seeded renders (supersampled 8×, blur σ 0.5–1.5 px, noise σ 2 at contrast
// 170, tilt 0–60°, dot 10–40 px, both polarities, N = 12 and 14).
#include "random_view.hpp"
#include "vision/targets/detector.hpp"

#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <cstdio>
#include <thread>

using namespace stewart::vision::targets;

namespace {

struct Outcome {
  int bits = 0, bin = 0;
  bool light = false, decoded = false;
  int wrong = 0;
  double err2 = 0, err2_uncorrected = -1;
};

}  // namespace

TEST_CASE("ring targets decode and locate under blur, noise and perspective (5000 renders)") {
  const int kRenders = 5000;
  std::vector<Outcome> out(kRenders);
  auto work = [&](int first, int step) {
    const RingCodebook b12(12, RingScheme::Schneider), b14(14, RingScheme::Schneider);
    DetectorOptions o12, o14;
    o12.bits = 12;
    o14.bits = 14;
    DetectorOptions u12 = o12, u14 = o14;
    u12.correct_perspective = u14.correct_perspective = false;
    RingTargetDetector d12(o12), d14(o14), n12(u12), n14(u14);
    for (int i = first; i < kRenders; i += step) {
      std::mt19937_64 rng(1000003ULL * static_cast<unsigned>(i) + 17);
      std::uniform_real_distribution<double> U(0.0, 1.0);
      test::ViewSpec s;
      s.bits = i % 2 ? 14 : 12;
      const RingCodebook& book = s.bits == 12 ? b12 : b14;
      s.id = 1 + static_cast<int>(U(rng) * book.size());
      s.light = (i / 2) % 2 == 0;
      s.dot_diameter_px = 10 + 30 * U(rng);
      s.tilt_rad = U(rng) * 60.0 * M_PI / 180.0;
      s.blur_sigma_px = 0.5 + U(rng);
      s.noise_sigma = 2.0;
      s.seed = static_cast<std::uint64_t>(i) + 1;
      const test::View v = test::renderView(book, s);
      Outcome& o = out[static_cast<std::size_t>(i)];
      o.bits = s.bits;
      o.light = s.light;
      o.bin = s.dot_diameter_px < 16 ? 0 : (s.dot_diameter_px < 24 ? 1 : 2);
      for (const auto& d : (s.bits == 12 ? d12 : d14).detect(v.image)) {
        if (d.id == s.id && !o.decoded) {
          o.decoded = true;
          o.err2 = (d.centre - v.true_centre).squaredNorm();
        } else {
          ++o.wrong;
        }
      }
      if (i % 3 == 0)  // the bias without the correction of step 5, on a third of the renders
        for (const auto& d : (s.bits == 12 ? n12 : n14).detect(v.image))
          if (d.id == s.id) o.err2_uncorrected = (d.centre - v.true_centre).squaredNorm();
    }
  };
  std::thread t1(work, 0, 2);
  work(1, 2);
  t1.join();

  // Table: N × polarity × dot diameter bin.
  const char* bins[3] = {"10-16", "16-24", "24-40"};
  std::printf("\n  N  polarity  dot px  renders  decoded%%  wrong  centre RMS px  uncorrected RMS px\n");
  int total = 0, decoded = 0, wrong = 0;
  std::array<double, 3> se{}, su{};
  std::array<int, 3> ne{}, nu{};
  for (const int bits : {12, 14})
    for (const bool light : {true, false})
      for (int bin = 0; bin < 3; ++bin) {
        int n = 0, ok = 0, w = 0, nc = 0, nuc = 0;
        double s2 = 0, u2 = 0;
        for (const Outcome& o : out) {
          if (o.bits != bits || o.light != light || o.bin != bin) continue;
          ++n;
          w += o.wrong;
          if (o.decoded) { ++ok; s2 += o.err2; ++nc; }
          if (o.err2_uncorrected >= 0) { u2 += o.err2_uncorrected; ++nuc; }
        }
        total += n; decoded += ok; wrong += w;
        se[static_cast<std::size_t>(bin)] += s2; ne[static_cast<std::size_t>(bin)] += nc;
        su[static_cast<std::size_t>(bin)] += u2; nu[static_cast<std::size_t>(bin)] += nuc;
        std::printf("  %2d  %-8s  %-6s  %7d  %7.2f  %5d  %13.4f  %18.4f\n", bits, light ? "light" : "dark", bins[bin], n,
                    100.0 * ok / std::max(1, n), w, std::sqrt(s2 / std::max(1, nc)), std::sqrt(u2 / std::max(1, nuc)));
      }
  std::printf("  all: %d renders, decoded %.2f %%, wrong IDs %d\n", total, 100.0 * decoded / total, wrong);
  for (int bin = 0; bin < 3; ++bin)
    std::printf("  dot %s px: centre RMS %.4f px (uncorrected ellipse centre %.4f px)\n", bins[bin],
                std::sqrt(se[static_cast<std::size_t>(bin)] / std::max(1, ne[static_cast<std::size_t>(bin)])),
                std::sqrt(su[static_cast<std::size_t>(bin)] / std::max(1, nu[static_cast<std::size_t>(bin)])));
  CHECK(wrong == 0);
  CHECK(decoded >= 0.995 * total);
  CHECK(std::sqrt(se[0] / ne[0]) <= 0.06);
  CHECK(std::sqrt((se[1] + se[2]) / (ne[1] + ne[2])) <= 0.03);
}
