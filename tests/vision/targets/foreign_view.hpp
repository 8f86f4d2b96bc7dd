// Test helper: seeded random views of a target of N_true segments to be read
// with another N_read (half of them 8 → 12), the foreign-target sweep of
// bench/sweep_foreign_targets and test_targets_cross_n: viewing angles 0–80°
// (half beyond 60°; plane normal vs line of sight, off-axis included,
// sweep_view.hpp), imaged dots 8–60 px, both polarities and schemes, blur σ
// 0.4–1.5 px, noise σ 1–4 grey, JPEG (quality 70–95) on 30 %, the detector's
// polarity auto or the target's own.
#pragma once

#include "sweep_view.hpp"
#include "vision/targets/ring_code.hpp"

#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <random>
#include <vector>

namespace stewart::vision::targets::test {

struct ForeignView {
  RingScheme scheme = RingScheme::Schneider;
  int n_true = 8, n_read = 12;
  Polarity polarity = Polarity::Auto;  ///< the detector's
  SweepSpec spec;
  SweepView view;
};

/// View i of the sweep; `own`: read with the target's own N (decode rate).
inline ForeignView foreignView(int i, bool own = false) {
  constexpr int kBits[5] = {8, 10, 12, 14, 16};
  constexpr double kDeg = M_PI / 180.0;
  std::mt19937_64 rng(9000011ULL * static_cast<unsigned>(i) + 77);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  ForeignView f;
  f.scheme = U(rng) < 0.5 ? RingScheme::Schneider : RingScheme::CctDecode;
  if (U(rng) >= 0.5) {
    f.n_true = kBits[static_cast<int>(5 * U(rng))];
    do f.n_read = kBits[static_cast<int>(5 * U(rng))]; while (f.n_read == f.n_true);
  }
  if (own) f.n_read = f.n_true;
  const RingCodebook book(f.n_true, f.scheme);
  SweepSpec& s = f.spec;
  s.id = book.ids()[static_cast<std::size_t>(U(rng) * book.size())];
  s.light = U(rng) < 0.5;
  s.view_rad = (U(rng) < 0.5 ? 60 * U(rng) : 60 + 20 * U(rng)) * kDeg;
  s.focal_px = U(rng) < 0.5 ? 900 : 2400;
  const double max_off = s.focal_px < 1000 ? std::atan(600.0 / 900.0) : std::atan(1280.0 / 2400.0);
  s.off_axis_rad = std::atan(std::sqrt(U(rng)) * std::tan(max_off));
  s.dot_major_px = 8 * std::pow(60.0 / 8, U(rng));
  s.blur_sigma_px = 0.4 + 1.1 * U(rng);
  s.noise_sigma = 1 + 3 * U(rng);
  s.seed = static_cast<std::uint64_t>(i) + 1;
  f.view = renderSweepView(book, s);
  if (U(rng) < 0.3) {
    std::vector<uchar> buf;
    cv::imencode(".jpg", f.view.image, buf, {cv::IMWRITE_JPEG_QUALITY, 70 + static_cast<int>(25 * U(rng))});
    f.view.image = cv::imdecode(buf, cv::IMREAD_GRAYSCALE);
  }
  f.polarity = U(rng) < 0.5 ? Polarity::Auto : s.light ? Polarity::Light : Polarity::Dark;
  return f;
}

}  // namespace stewart::vision::targets::test
