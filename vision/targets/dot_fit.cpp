#include "vision/targets/dot_fit.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>

namespace stewart::vision::targets {
namespace {

constexpr double kInvSqrt2 = 0.7071067811865476, kInvSqrt2Pi = 0.3989422804014327;
using Vec8 = Eigen::Matrix<double, 8, 1>;
using Mat8 = Eigen::Matrix<double, 8, 8>;

// Parameters: c (2), Q = [q0 q1; q1 q2] (3), I_g, ΔI, s.
struct Params {
  Eigen::Vector2d c;
  double q0, q1, q2, ground, contrast, s;
};

Params fromEllipse(const Ellipse& e, double ground, double dot) {
  const Eigen::Matrix2d A = e.A();
  const Eigen::Matrix2d Q = (A * A.transpose()).inverse();
  return {e.centre, Q(0, 0), Q(0, 1), Q(1, 1), ground, dot - ground, 0.9};
}

bool toEllipse(const Params& p, Ellipse& e) {
  Eigen::Matrix2d Q;
  Q << p.q0, p.q1, p.q1, p.q2;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(Q);
  if (!(es.eigenvalues()(0) > 0)) return false;
  e.centre = p.c;
  e.a = 1.0 / std::sqrt(es.eigenvalues()(0));  // smallest eigenvalue ↔ major axis
  e.b = 1.0 / std::sqrt(es.eigenvalues()(1));
  const Eigen::Vector2d major = es.eigenvectors().col(0);
  e.theta = std::atan2(major.y(), major.x());
  return true;
}

// Φ(−z) (the standard normal's upper tail at z) and the density φ(z) from one
// exponential: erfc(x) = t·P(t)·e^(−x²), t = 1/(1 + p·x), x = |z|/√2 ≥ 0, with
// Abramowitz & Stegun 7.1.26 (|error| ≤ 1.5·10⁻⁷ in erfc, i.e. ≤ 3·10⁻⁵ grey
// levels at a contrast of 200: far below the noise); e^(−x²) = e^(−z²/2) = √(2π)·φ.
inline void upperTail(double z, double& Phi, double& phi) {
  const double e = std::exp(-0.5 * z * z);
  phi = kInvSqrt2Pi * e;
  const double x = std::abs(z) * kInvSqrt2;
  const double t = 1.0 / (1.0 + 0.3275911 * x);
  const double poly = t * (0.254829592 + t * (-0.284496736 + t * (1.421413741 + t * (-1.453152027 + t * 1.061405429))));
  const double erfc_x = poly * e;
  Phi = z >= 0 ? 0.5 * erfc_x : 1.0 - 0.5 * erfc_x;
}

// Accumulates JᵀJ, Jᵀr and Σr² over the pixels within `band` of the ellipse and
// with F = ρ² − 1 ≤ max_F; returns their count. JᵀJ's lower triangle is summed
// by hand (36 products per pixel), which the compiler unrolls.
int accumulate(const std::vector<DotPixel>& px, const Params& p, double band, double max_F, Mat8& H, Vec8& b,
               double& ss) {
  double h[8][8] = {}, bb[8] = {};
  ss = 0;
  int n = 0;
  const double inv_s = 1.0 / p.s;
  for (const DotPixel& q : px) {
    const double u1 = q.x - p.c.x(), u2 = q.y - p.c.y();
    const double w1 = p.q0 * u1 + p.q1 * u2, w2 = p.q1 * u1 + p.q2 * u2;
    const double g2 = w1 * w1 + w2 * w2;
    if (!(g2 > 1e-18)) continue;
    const double F = u1 * w1 + u2 * w2 - 1.0;
    if (F > max_F || F <= -1.0) continue;
    const double inv_g = 1.0 / std::sqrt(g2), rho = std::sqrt(1.0 + F);
    const double d = (rho - 1.0) * rho * inv_g;  // exact for a circle
    if (std::abs(d) > band) continue;
    const double z = d * inv_s;
    double Phi, phi;
    upperTail(z, Phi, phi);
    const double r = q.v - (p.ground + p.contrast * Phi);
    const double dI_dd = -p.contrast * phi * inv_s;
    // d = (F + 1 − ρ)/g: ∂d = F'·(1 − 1/(2ρ))/g − d·g'/g with ∂F/∂u = 2w, ∂g/∂u = Qw/g,
    // ∂F/∂q = (u1², 2u1u2, u2²), g' = (w·∂w)/g; ∂d/∂c = −∂d/∂u.
    const double Qw1 = p.q0 * w1 + p.q1 * w2, Qw2 = p.q1 * w1 + p.q2 * w2;
    const double a = (1.0 - 0.5 / rho) * inv_g, k = d * inv_g * inv_g;
    const double dd_du1 = 2.0 * w1 * a - k * Qw1, dd_du2 = 2.0 * w2 * a - k * Qw2;
    const double dd_q0 = u1 * u1 * a - k * (w1 * u1);
    const double dd_q1 = 2.0 * u1 * u2 * a - k * (w1 * u2 + w2 * u1);
    const double dd_q2 = u2 * u2 * a - k * (w2 * u2);
    const double J[8] = {-dI_dd * dd_du1, -dI_dd * dd_du2, dI_dd * dd_q0, dI_dd * dd_q1, dI_dd * dd_q2, 1.0, Phi,
                         p.contrast * phi * z * inv_s};
    for (int i = 0; i < 8; ++i) {
      for (int j = 0; j <= i; ++j) h[i][j] += J[i] * J[j];
      bb[i] += J[i] * r;
    }
    ss += r * r;
    ++n;
  }
  for (int i = 0; i < 8; ++i) {
    b(i) = bb[i];
    for (int j = 0; j <= i; ++j) H(i, j) = H(j, i) = h[i][j];
  }
  return n;
}

// The pixels within band_px + 0.5 of the start ellipse's edge (half a pixel more
// than the band: the fit moves it a little) and with F ≤ max_F + 0.2, row by row.
void gatherPixels(const cv::Mat& grey, const Ellipse& start, const Params& p, double band_px, double max_F,
                  std::vector<DotPixel>& pixels) {
  // Box: the ellipse grown by the band (and one pixel), clipped to the image.
  const double c = std::cos(start.theta), sn = std::sin(start.theta);
  const double ga = start.a + band_px + 1, gb = start.b + band_px + 1;
  const double hx = std::sqrt(ga * ga * c * c + gb * gb * sn * sn), hy = std::sqrt(ga * ga * sn * sn + gb * gb * c * c);
  const int x0 = std::max(0, static_cast<int>(std::floor(start.centre.x() - hx)));
  const int x1 = std::min(grey.cols - 1, static_cast<int>(std::ceil(start.centre.x() + hx)));
  const int y0 = std::max(0, static_cast<int>(std::floor(start.centre.y() - hy)));
  const int y1 = std::min(grey.rows - 1, static_cast<int>(std::ceil(start.centre.y() + hy)));
  // Per row, only the x between the outer limit (F ≤ max_F + 0.2) and outside the
  // inner disc ρ < ρ_in, where d ≤ (ρ − 1)·b < −(band + 0.5) for sure, are tested
  // (both bounds widened by a pixel: the pixels kept are those of the full box).
  const double Fo = max_F + 0.2, rho_in = 1.0 - (band_px + 0.5) / start.b - 0.05;
  const double Fi = rho_in > 0.2 ? rho_in * rho_in - 1.0 : -2.0;
  // Interval of u1 where q0·u1² + 2·q1·u2·u1 + q2·u2² − 1 ≤ Fl in row u2 (false: empty).
  auto span = [&](double u2, double Fl, double& lo, double& hi) {
    const double bq = p.q1 * u2, D = bq * bq - p.q0 * (p.q2 * u2 * u2 - 1.0 - Fl);
    if (!(D >= 0)) return false;
    const double r = std::sqrt(D);
    lo = (-bq - r) / p.q0;
    hi = (-bq + r) / p.q0;
    return true;
  };
  pixels.clear();
  for (int y = y0; y <= y1; ++y) {
    const unsigned char* row = grey.ptr<unsigned char>(y);
    const double u2 = y - p.c.y();
    double lo, hi, ilo = 1, ihi = -1;
    if (!span(u2, Fo, lo, hi)) continue;
    const int xa = std::max(x0, static_cast<int>(std::floor(p.c.x() + lo)) - 1);
    const int xb = std::min(x1, static_cast<int>(std::ceil(p.c.x() + hi)) + 1);
    int ia = xb + 1, ib = xb;  // the inner run to skip, [ia, ib)
    if (Fi > -1.0 && span(u2, Fi, ilo, ihi)) {
      ia = static_cast<int>(std::ceil(p.c.x() + ilo)) + 1;
      ib = static_cast<int>(std::floor(p.c.x() + ihi));
    }
    for (int x = xa; x <= xb; ++x) {
      if (x == ia && ia < ib) x = ib;
      const double u1 = x - p.c.x();
      const double w1 = p.q0 * u1 + p.q1 * u2, w2 = p.q1 * u1 + p.q2 * u2;
      const double gg = std::sqrt(w1 * w1 + w2 * w2);
      const double F = u1 * w1 + u2 * w2 - 1.0;
      if (!(gg > 1e-9 && F > -1.0 && F <= max_F + 0.2)) continue;
      const double rho = std::sqrt(1.0 + F);
      if (std::abs((rho - 1.0) * rho / gg) <= band_px + 0.5)
        pixels.push_back({static_cast<float>(x), static_cast<float>(y), static_cast<float>(row[x])});
    }
  }
}

}  // namespace

DotFit fitDotIntensity(const cv::Mat& grey, const Ellipse& start, double ground, double dot,
                       std::vector<DotPixel>& pixels, double band_px, double max_rho, int max_iterations) {
  DotFit f;
  const double max_F = max_rho * max_rho - 1.0;  // F = ρ² − 1
  Params p = fromEllipse(start, ground, dot);
  gatherPixels(grey, start, p, band_px, max_F, pixels);
  Mat8 H;
  Vec8 b;
  double ss = 0;
  int n = 0;
  bool converged = false;
  for (int it = 0; it < max_iterations; ++it) {
    n = accumulate(pixels, p, band_px, max_F, H, b, ss);
    if (n < 40) return f;
    const Eigen::LDLT<Mat8> ldlt(H);
    if (ldlt.info() != Eigen::Success) return f;
    const Vec8 step = ldlt.solve(b);
    if (!step.allFinite()) return f;
    p.c += step.head<2>();
    p.q0 += step(2);
    p.q1 += step(3);
    p.q2 += step(4);
    p.ground += step(5);
    p.contrast += step(6);
    p.s += step(7);
    f.iterations = it + 1;
    if (!(p.s > 0.2 && p.s < 5.0) || (p.c - start.centre).norm() > 0.5) return f;
    if (step.head<2>().norm() < 1e-4) {  // H, ss of the last step's start: its change is negligible
      converged = true;
      break;
    }
  }
  if (!converged || !toEllipse(p, f.ellipse)) return f;
  const double var = ss / std::max(1, n - 8);
  const Mat8 C = H.inverse() * var;
  f.centre_covariance = C.topLeftCorner<2, 2>();
  f.ground = p.ground;
  f.contrast = p.contrast;
  f.blur_px = p.s;
  f.rms_grey = std::sqrt(ss / n);
  f.pixels = n;
  f.ok = f.centre_covariance.allFinite() && f.centre_covariance.determinant() > 0;
  return f;
}

}  // namespace stewart::vision::targets
