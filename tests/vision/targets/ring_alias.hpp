// Test helper: which rings of N_true segments are *physically* rings of N_read
// segments too (every transition on both grids, e.g. 8-bit arcs of 90° under
// N = 12), and the N_read code such a ring carries. Used by the cross-N tests
// and bench/sweep_foreign_targets.
#pragma once

#include "vision/targets/ring_code.hpp"
#include "vision/targets/ring_geometry.hpp"

#include <cmath>
#include <cstdint>
#include <vector>

namespace stewart::vision::targets::test {

/// Exact transition angles of a segment pattern of N segments.
inline std::vector<double> patternTransitions(std::uint32_t segments, int n) {
  constexpr double kTau = 6.283185307179586;
  std::vector<double> a;
  for (int k = 0; k < n; ++k)
    if (((segments >> k) & 1u) != ((segments >> ((k + n - 1) % n)) & 1u)) a.push_back(kTau * k / n);
  return a;
}

/// The same physical ring under both N: every transition on the other grid too.
inline bool isGeometricAlias(std::uint32_t segments, int n_true, int n_read) {
  const auto a = patternTransitions(segments, n_true);
  return static_cast<int>(a.size()) <= n_read && fitSegmentGrid(a, n_read).max_abs < 1e-9;
}

/// The pattern of an alias as read with n_read segments (grid phase from its transitions).
inline std::uint32_t resampled(std::uint32_t segments, int n_true, int n_read) {
  constexpr double kTau = 6.283185307179586;
  const double phase = fitSegmentGrid(patternTransitions(segments, n_true), n_read).phase;
  std::uint32_t out = 0;
  for (int k = 0; k < n_read; ++k) {
    const double a = std::fmod(phase + kTau * (k + 0.5) / n_read + 2 * kTau, kTau);
    out |= ((segments >> static_cast<int>(a / kTau * n_true)) & 1u) << k;
  }
  return out;
}

/// The N_read code (smallest rotation) an alias ring carries.
inline std::uint32_t aliasCode(const RingCodebook& read_book, std::uint32_t segments, int n_true) {
  const int n = read_book.bits();
  return smallestRotation(read_book.wordOf(resampled(segments, n_true, n)), n);
}

}  // namespace stewart::vision::targets::test
