// Samples and sub-pixel edge crossings along rays of a dot's ellipse-normalised
// frame (detector internals, shared by its steps).
#pragma once

#include "kinematics/small_math.hpp"
#include "vision/targets/ellipse.hpp"

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace stewart::vision::targets {

inline Eigen::Vector2d unit(double phi) { return {std::cos(phi), std::sin(phi)}; }

// unit(2π·(i + 0.5)/n), i < n: the directions of n rays, computed once per n and thread.
inline const Eigen::Vector2d& rayDir(int i, int n) {
  thread_local std::vector<std::vector<Eigen::Vector2d>> tables;
  if (static_cast<std::size_t>(n) >= tables.size()) tables.resize(static_cast<std::size_t>(n) + 1);
  std::vector<Eigen::Vector2d>& t = tables[static_cast<std::size_t>(n)];
  if (t.empty())
    for (int k = 0; k < n; ++k) t.push_back(unit(kTwoPi * (k + 0.5) / n));
  return t[static_cast<std::size_t>(i)];
}

// unit(2π·j/n), j < n: the sample directions of an n-sample angular profile, computed once per n and thread.
inline const Eigen::Vector2d& profileDir(int j, int n) {
  thread_local std::vector<std::vector<Eigen::Vector2d>> tables;
  if (static_cast<std::size_t>(n) >= tables.size()) tables.resize(static_cast<std::size_t>(n) + 1);
  std::vector<Eigen::Vector2d>& t = tables[static_cast<std::size_t>(n)];
  if (t.empty())
    for (int k = 0; k < n; ++k) t.push_back(unit(kTwoPi * k / n));
  return t[static_cast<std::size_t>(j)];
}

// Mean grey level on a circle of normalised radius rho (n samples).
inline double ringMean(const cv::Mat& g, const Ellipse& e, double rho, int n) {
  const Eigen::Matrix2d A = e.A();
  double s = 0;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d p = e.centre + rho * (A * rayDir(i, n));
    s += sampleBilinear(g, p.x(), p.y());
  }
  return s / n;
}

// Half extents of the ellipse scaled by s.
inline void halfExtent(const Ellipse& e, double s, double& hx, double& hy) {
  const double c = std::cos(e.theta), sn = std::sin(e.theta);
  hx = s * std::sqrt(e.a * e.a * c * c + e.b * e.b * sn * sn);
  hy = s * std::sqrt(e.a * e.a * sn * sn + e.b * e.b * c * c);
}

// Bilinear sample as sampleBilinear() for a point known to lie inside the image
// (no clamping; the same arithmetic, so the same value).
inline float sampleInside(const unsigned char* base, std::size_t step, double x, double y) {
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const float fx = static_cast<float>(x - x0), fy = static_cast<float>(y - y0);
  const unsigned char* p = base + static_cast<std::size_t>(y0) * step + x0;
  const unsigned char* q = p + step;
  const float top = p[0] + fx * (p[1] - p[0]);
  const float bot = q[0] + fx * (q[1] - q[0]);
  return top + fy * (bot - top);
}

// Crossing of `level` along p(ρ) = c + ρ·d for ρ in [rho0, rho1] (samples every
// step_px from rho0), from the side where sign·(v − level) > 0 (ρ below the
// crossing) to the other; the crossing nearest to rho_expect (of two as near, the
// one at smaller ρ). d is the image vector of the normalised unit direction.
// window > 0: only a crossing within `window` of rho_expect is wanted — the
// samples outside are skipped (the grid stays that of [rho0, rho1], so the result
// is the full search's whenever its crossing lies within the window, and false
// otherwise).
//
// The grid's intervals are examined from rho_expect outward and the search stops
// once every interval left lies farther from rho_expect than the crossing found:
// the result is the one of scanning the whole grid (the same grid points, by the
// same repeated addition, the same samples and interpolation), at a fraction of
// the samples when the edge is near where it is expected.
inline bool findEdge(const cv::Mat& g, const Eigen::Vector2d& c, const Eigen::Vector2d& d, double rho0, double rho1,
                     double level, double sign, double rho_expect, double step_px, double& rho_out, double window = 0) {
  const double len = d.norm();
  if (!(len > 1e-9)) return false;
  const double dr = step_px / len;
  double r = rho0;
  if (window > 0) {  // the last grid point at or below rho_expect − window
    while (r + dr <= rho_expect - window) r += dr;
    rho1 = std::min(rho1, rho_expect + window + dr);
  }
  // The whole segment inside the image: no clamping needed (a segment is convex).
  const double xmax = g.cols - 1.001, ymax = g.rows - 1.001;
  auto inside = [&](double t) {
    const double x = c.x() + t * d.x(), y = c.y() + t * d.y();
    return x >= 0 && y >= 0 && x <= xmax && y <= ymax;
  };
  const bool unclamped = inside(r) && inside(rho1 + dr);
  const unsigned char* base = g.ptr<unsigned char>(0);
  const std::size_t step = g.step[0];
  auto sample = [&](double t) {
    const double x = c.x() + t * d.x(), y = c.y() + t * d.y();
    return unclamped ? sampleInside(base, step, x, y) : sampleBilinear(g, x, y);
  };
  const double rmax = rho1 + 1e-12;
  bool found = false;
  double best = 0;
  // Grid points r_k = r_{k−1} + dr (k ≤ n, r_n ≤ rmax), extended on demand; their
  // values sign·(v − level), sampled on demand. Interval k is [r_{k−1}, r_k].
  constexpr int kMaxGrid = 512;
  if (!(rmax - r < (kMaxGrid - 8) * dr)) {  // a very long ray: one scan of the whole grid
    double prev_r = r;
    double prev_s = sign * (sample(r) - level);
    for (r += dr; r <= rmax; r += dr) {
      const double s = sign * (sample(r) - level);
      if (prev_s > 0 && s <= 0) {
        const double x = prev_r + (r - prev_r) * prev_s / (prev_s - s);
        if (!found || std::abs(x - rho_expect) < std::abs(best - rho_expect)) best = x;
        found = true;
      }
      prev_r = r;
      prev_s = s;
    }
  } else {
    double rg[kMaxGrid], sv[kMaxGrid];
    bool have[kMaxGrid];
    int n = 0;
    rg[0] = r;
    have[0] = false;
    auto extend = [&]() {
      const double next = rg[n] + dr;
      if (!(next <= rmax) || n + 1 >= kMaxGrid) return false;
      rg[++n] = next;
      have[n] = false;
      return true;
    };
    auto value = [&](int k) {
      if (!have[k]) {
        sv[k] = sign * (sample(rg[k]) - level);
        have[k] = true;
      }
      return sv[k];
    };
    // Lower bounds of |x − rho_expect| for a crossing x in interval k: left of rho_expect (r_k < rho_expect)
    // rho_expect − r_k; from the one reaching it on, r_{k−1} − rho_expect or 0.
    auto boundLeft = [&](int k) { return rho_expect - rg[k]; };
    auto boundRight = [&](int k) { return std::max(0.0, rg[k - 1] - rho_expect); };
    while (rg[n] < rho_expect && extend()) {
    }
    // The first interval reaching rho_expect (n + 1 when the grid ends below it).
    int right = rg[n] >= rho_expect ? std::max(1, n) : n + 1;
    while (right > 1 && rg[right - 1] >= rho_expect) --right;
    int left = right - 1;
    double best_dist = 0;
    int best_k = 0;
    constexpr double kSlack = 1e-9;  // rounding of the interpolated crossing against its interval
    for (;;) {
      const bool has_right = right <= n || extend();
      const bool has_left = left >= 1;
      if (!has_right && !has_left) break;
      const double br = has_right ? boundRight(right) : 0.0, bl = has_left ? boundLeft(left) : 0.0;
      const bool take_left = has_left && (!has_right || bl <= br);
      const int k = take_left ? left : right;
      if (found && (take_left ? bl : br) > best_dist + kSlack) break;
      if (take_left) --left; else ++right;
      const double prev_s = value(k - 1);
      if (!(prev_s > 0)) continue;
      const double s = value(k);
      if (!(s <= 0)) continue;
      const double x = rg[k - 1] + (rg[k] - rg[k - 1]) * prev_s / (prev_s - s);
      const double dist = std::abs(x - rho_expect);
      if (!found || dist < best_dist || (dist == best_dist && k < best_k)) {
        best = x;
        best_dist = dist;
        best_k = k;
      }
      found = true;
    }
  }
  if (window > 0 && found && std::abs(best - rho_expect) > window) found = false;
  rho_out = best;
  return found;
}

}  // namespace stewart::vision::targets
