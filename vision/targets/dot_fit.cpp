#include "vision/targets/dot_fit.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <opencv2/core/hal/intrin.hpp>

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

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
  const SymmetricEigen2 es = symmetricEigen2(p.q0, p.q1, p.q2);  // Q = [q0 q1; q1 q2]
  if (!(es.lo > 0)) return false;
  e.centre = p.c;
  e.a = 1.0 / std::sqrt(es.lo);  // smallest eigenvalue ↔ major axis, at right angles to the largest's
  e.b = 1.0 / std::sqrt(es.hi);
  e.theta = es.loAngle();
  return true;
}

// Per-pixel terms of one accumulate() call (struct of arrays), per thread; grown once, then reused.
constexpr std::size_t kRow = 10;
struct Terms {
  std::vector<double> u1, u2, w1, w2, inv_g, rho, d, v, z, e, J;  // J: per pixel J₀ … J₇, r, 0 (kRow)
  void reserve(std::size_t n) {
    if (u1.size() >= n) return;
    for (std::vector<double>* a : {&u1, &u2, &w1, &w2, &inv_g, &rho, &d, &v, &z, &e}) a->resize(n);
    J.resize(kRow * n);
  }
};

// Accumulates JᵀJ, Jᵀr and Σr² over the pixels within `band` of the ellipse and
// with F = ρ² − 1 ≤ max_F; returns their count. In three passes over the pixels:
// (1) the distance d and the pixels kept, (2) the residual r and the Jacobian row J
// of each kept pixel (two pixels per SIMD vector where there is one, e^(−z²/2) by
// std::exp), (3) the sums in pixel order (JᵀJ's lower triangle by hand, 36
// products per pixel). Every value is computed by the same operations in the same
// order as one pass per pixel would (IEEE double, no contraction): the sums are
// those of the pixel-by-pixel loop, bit for bit.
int accumulate(const std::vector<DotPixel>& px, const Params& p, double band, double max_F, Mat8& H, Vec8& b,
               double& ss) {
  thread_local Terms t;
  const std::size_t total = px.size();
  t.reserve(total + 2);
  const double inv_s = 1.0 / p.s;
  const double cx = p.c.x(), cy = p.c.y(), q0 = p.q0, q1 = p.q1, q2 = p.q2;
  // Pass 1: d per pixel; the kept ones, in order, into t.*[0 … m).
  std::size_t m = 0;
  auto keepScalar = [&](const DotPixel& q) {
    const double u1 = q.x - cx, u2 = q.y - cy;
    const double w1 = q0 * u1 + q1 * u2, w2 = q1 * u1 + q2 * u2;
    const double g2 = w1 * w1 + w2 * w2;
    if (!(g2 > 1e-18)) return;
    const double F = u1 * w1 + u2 * w2 - 1.0;
    if (F > max_F || F <= -1.0) return;
    const double inv_g = 1.0 / std::sqrt(g2), rho = std::sqrt(1.0 + F);
    const double d = (rho - 1.0) * rho * inv_g;  // exact for a circle
    if (std::abs(d) > band) return;
    t.u1[m] = u1; t.u2[m] = u2; t.w1[m] = w1; t.w2[m] = w2; t.inv_g[m] = inv_g; t.rho[m] = rho; t.d[m] = d;
    t.v[m] = q.v;
    ++m;
  };
  std::size_t i = 0;
#if CV_SIMD128_64F
  {
    using V = cv::v_float64x2;
    const V vcx = cv::v_setall_f64(cx), vcy = cv::v_setall_f64(cy), vq0 = cv::v_setall_f64(q0),
            vq1 = cv::v_setall_f64(q1), vq2 = cv::v_setall_f64(q2), one = cv::v_setall_f64(1.0),
            eps = cv::v_setall_f64(1e-18), vmax = cv::v_setall_f64(max_F), vmin = cv::v_setall_f64(-1.0),
            vband = cv::v_setall_f64(band);
    alignas(16) double U1[2], U2[2], W1[2], W2[2], IG[2], RH[2], D[2];
    for (; i + 2 <= total; i += 2) {
      const DotPixel &a = px[i], &c = px[i + 1];
      const V u1 = V(a.x, c.x) - vcx, u2 = V(a.y, c.y) - vcy;
      const V w1 = vq0 * u1 + vq1 * u2, w2 = vq1 * u1 + vq2 * u2;
      const V g2 = w1 * w1 + w2 * w2;
      const V F = u1 * w1 + u2 * w2 - one;
      const V inv_g = one / cv::v_sqrt(g2), rho = cv::v_sqrt(one + F);
      const V d = (rho - one) * rho * inv_g;
      const V keep = (g2 > eps) & ~(F > vmax) & ~(F <= vmin) & ~(cv::v_abs(d) > vband);
      const int mask = cv::v_signmask(keep);
      if (!mask) continue;
      cv::v_store_aligned(U1, u1); cv::v_store_aligned(U2, u2); cv::v_store_aligned(W1, w1);
      cv::v_store_aligned(W2, w2); cv::v_store_aligned(IG, inv_g); cv::v_store_aligned(RH, rho);
      cv::v_store_aligned(D, d);
      for (int l = 0; l < 2; ++l) {
        if (!((mask >> l) & 1)) continue;
        t.u1[m] = U1[l]; t.u2[m] = U2[l]; t.w1[m] = W1[l]; t.w2[m] = W2[l]; t.inv_g[m] = IG[l]; t.rho[m] = RH[l];
        t.d[m] = D[l];
        t.v[m] = px[i + l].v;
        ++m;
      }
    }
  }
#endif
  for (; i < total; ++i) keepScalar(px[i]);
  // Pass 2: r and J of the kept pixels.
  for (std::size_t k = 0; k < m; ++k) {
    t.z[k] = t.d[k] * inv_s;
    t.e[k] = std::exp(-0.5 * t.z[k] * t.z[k]);
  }
  const double ground = p.ground, contrast = p.contrast;
  // Φ(−z) (the standard normal's upper tail at z) and the density φ(z) from one
  // exponential: erfc(x) = t·P(t)·e^(−x²), t = 1/(1 + p·x), x = |z|/√2 ≥ 0, with
  // Abramowitz & Stegun 7.1.26 (|error| ≤ 1.5·10⁻⁷ in erfc, i.e. ≤ 3·10⁻⁵ grey
  // levels at a contrast of 200: far below the noise); e^(−x²) = e^(−z²/2) = √(2π)·φ.
  auto termsScalar = [&](std::size_t k) {
    const double z = t.z[k], e = t.e[k];
    const double phi = kInvSqrt2Pi * e;
    const double x = std::abs(z) * kInvSqrt2;
    const double tt = 1.0 / (1.0 + 0.3275911 * x);
    const double poly =
        tt * (0.254829592 + tt * (-0.284496736 + tt * (1.421413741 + tt * (-1.453152027 + tt * 1.061405429))));
    const double erfc_x = poly * e;
    const double Phi = z >= 0 ? 0.5 * erfc_x : 1.0 - 0.5 * erfc_x;
    const double r = t.v[k] - (ground + contrast * Phi);
    const double dI_dd = -contrast * phi * inv_s;
    // d = (F + 1 − ρ)/g: ∂d = F'·(1 − 1/(2ρ))/g − d·g'/g with ∂F/∂u = 2w, ∂g/∂u = Qw/g,
    // ∂F/∂q = (u1², 2u1u2, u2²), g' = (w·∂w)/g; ∂d/∂c = −∂d/∂u.
    const double u1 = t.u1[k], u2 = t.u2[k], w1 = t.w1[k], w2 = t.w2[k], inv_g = t.inv_g[k], rho = t.rho[k],
                 d = t.d[k];
    const double Qw1 = q0 * w1 + q1 * w2, Qw2 = q1 * w1 + q2 * w2;
    const double a = (1.0 - 0.5 / rho) * inv_g, kk = d * inv_g * inv_g;
    const double dd_du1 = 2.0 * w1 * a - kk * Qw1, dd_du2 = 2.0 * w2 * a - kk * Qw2;
    const double dd_q0 = u1 * u1 * a - kk * (w1 * u1);
    const double dd_q1 = 2.0 * u1 * u2 * a - kk * (w1 * u2 + w2 * u1);
    const double dd_q2 = u2 * u2 * a - kk * (w2 * u2);
    double* J = &t.J[kRow * k];
    J[8] = r;
    J[9] = 0.0;
    J[0] = -dI_dd * dd_du1;
    J[1] = -dI_dd * dd_du2;
    J[2] = dI_dd * dd_q0;
    J[3] = dI_dd * dd_q1;
    J[4] = dI_dd * dd_q2;
    J[5] = 1.0;
    J[6] = Phi;
    J[7] = contrast * phi * z * inv_s;
  };
  std::size_t k = 0;
#if CV_SIMD128_64F
  {
    using V = cv::v_float64x2;
    auto all = [](double x) { return cv::v_setall_f64(x); };
    const V one = all(1.0), half = all(0.5), two = all(2.0), zero = all(0.0), vq0 = all(q0), vq1 = all(q1),
            vq2 = all(q2), vg = all(ground), vc = all(contrast), vmc = all(-contrast), vis = all(inv_s);
    for (; k + 2 <= m; k += 2) {
      const V z = cv::v_load(&t.z[k]), e = cv::v_load(&t.e[k]);
      const V phi = all(kInvSqrt2Pi) * e;
      const V x = cv::v_abs(z) * all(kInvSqrt2);
      const V tt = one / (one + all(0.3275911) * x);
      const V poly = tt * (all(0.254829592) +
                           tt * (all(-0.284496736) + tt * (all(1.421413741) + tt * (all(-1.453152027) + tt * all(1.061405429)))));
      const V erfc_x = poly * e;
      const V Phi = cv::v_select(z >= zero, half * erfc_x, one - half * erfc_x);
      const V r = cv::v_load(&t.v[k]) - (vg + vc * Phi);
      const V dI_dd = vmc * phi * vis;
      const V u1 = cv::v_load(&t.u1[k]), u2 = cv::v_load(&t.u2[k]), w1 = cv::v_load(&t.w1[k]),
              w2 = cv::v_load(&t.w2[k]), inv_g = cv::v_load(&t.inv_g[k]), rho = cv::v_load(&t.rho[k]),
              d = cv::v_load(&t.d[k]);
      const V Qw1 = vq0 * w1 + vq1 * w2, Qw2 = vq1 * w1 + vq2 * w2;
      const V a = (one - half / rho) * inv_g, kk = d * inv_g * inv_g;
      const V dd_du1 = two * w1 * a - kk * Qw1, dd_du2 = two * w2 * a - kk * Qw2;
      const V dd_q0 = u1 * u1 * a - kk * (w1 * u1);
      const V dd_q1 = two * u1 * u2 * a - kk * (w1 * u2 + w2 * u1);
      const V dd_q2 = u2 * u2 * a - kk * (w2 * u2);
      const V mdI = dI_dd ^ all(-0.0);  // −dI_dd (the sign bit flipped)
      // Rows of the two pixels: (J_j, J_j+1) of pixel k and of pixel k + 1 from the lanes.
      double* row0 = &t.J[kRow * k];
      double* row1 = row0 + kRow;
      auto rows = [&](int j, const V& first, const V& second) {  // J_j, J_j+1 (lanes: pixels k, k + 1)
        V lo, hi;
        cv::v_zip(first, second, lo, hi);
        cv::v_store(row0 + j, lo);
        cv::v_store(row1 + j, hi);
      };
      rows(0, mdI * dd_du1, mdI * dd_du2);
      rows(2, dI_dd * dd_q0, dI_dd * dd_q1);
      rows(4, dI_dd * dd_q2, one);
      rows(6, Phi, vc * phi * z * vis);
      rows(8, r, zero);
    }
  }
#endif
  for (; k < m; ++k) termsScalar(k);
  // Pass 3: the sums, in pixel order. With SIMD, entry pairs (i, j), (i, j + 1) of
  // row i: J_i·(J_j, J_j+1) (the pair past the diagonal is discarded), in three
  // sweeps that keep their sums in registers; r = J₈.
  double h[8][8] = {}, bb[8] = {};
  ss = 0;
  const double* Jall = t.J.data();
#if CV_SIMD128_64F
  {
    using V = cv::v_float64x2;
    alignas(16) double out[2];
    auto put = [&](int i, int j, const V& acc) {  // h[i][j], h[i][j + 1] (when j + 1 ≤ i)
      cv::v_store_aligned(out, acc);
      h[i][j] = out[0];
      if (j + 1 <= i) h[i][j + 1] = out[1];
    };
    auto bcast = [](double x) { return cv::v_setall_f64(x); };
    {  // rows 0 … 5
      V a00 = cv::v_setzero_f64(), a10 = a00, a20 = a00, a22 = a00, a30 = a00, a32 = a00, a40 = a00, a42 = a00,
        a44 = a00, a50 = a00, a52 = a00, a54 = a00;
      for (std::size_t q = 0; q < m; ++q) {
        const double* J = Jall + kRow * q;
        const V j01 = cv::v_load(J), j23 = cv::v_load(J + 2), j45 = cv::v_load(J + 4);
        a00 += bcast(J[0]) * j01;
        a10 += bcast(J[1]) * j01;
        const V s2 = bcast(J[2]), s3 = bcast(J[3]), s4 = bcast(J[4]), s5 = bcast(J[5]);
        a20 += s2 * j01; a22 += s2 * j23;
        a30 += s3 * j01; a32 += s3 * j23;
        a40 += s4 * j01; a42 += s4 * j23; a44 += s4 * j45;
        a50 += s5 * j01; a52 += s5 * j23; a54 += s5 * j45;
      }
      put(0, 0, a00); put(1, 0, a10); put(2, 0, a20); put(2, 2, a22); put(3, 0, a30); put(3, 2, a32);
      put(4, 0, a40); put(4, 2, a42); put(4, 4, a44); put(5, 0, a50); put(5, 2, a52); put(5, 4, a54);
    }
    {  // rows 6, 7
      V a60 = cv::v_setzero_f64(), a62 = a60, a64 = a60, a66 = a60, a70 = a60, a72 = a60, a74 = a60, a76 = a60;
      for (std::size_t q = 0; q < m; ++q) {
        const double* J = Jall + kRow * q;
        const V j01 = cv::v_load(J), j23 = cv::v_load(J + 2), j45 = cv::v_load(J + 4), j67 = cv::v_load(J + 6);
        const V s6 = bcast(J[6]), s7 = bcast(J[7]);
        a60 += s6 * j01; a62 += s6 * j23; a64 += s6 * j45; a66 += s6 * j67;
        a70 += s7 * j01; a72 += s7 * j23; a74 += s7 * j45; a76 += s7 * j67;
      }
      put(6, 0, a60); put(6, 2, a62); put(6, 4, a64); put(6, 6, a66);
      put(7, 0, a70); put(7, 2, a72); put(7, 4, a74); put(7, 6, a76);
    }
    {  // Jᵀr and Σr²
      V b0 = cv::v_setzero_f64(), b2 = b0, b4 = b0, b6 = b0, b8 = b0;
      for (std::size_t q = 0; q < m; ++q) {
        const double* J = Jall + kRow * q;
        const V sr = bcast(J[8]);
        b0 += sr * cv::v_load(J); b2 += sr * cv::v_load(J + 2); b4 += sr * cv::v_load(J + 4);
        b6 += sr * cv::v_load(J + 6); b8 += sr * cv::v_load(J + 8);
      }
      for (const auto& [j, acc] : {std::pair<int, V>{0, b0}, {2, b2}, {4, b4}, {6, b6}}) {
        cv::v_store_aligned(out, acc);
        bb[j] = out[0];
        bb[j + 1] = out[1];
      }
      cv::v_store_aligned(out, b8);
      ss = out[0];
    }
  }
#else
  for (std::size_t q = 0; q < m; ++q) {
    const double* J = Jall + kRow * q;
    const double r = J[8];
    for (int i8 = 0; i8 < 8; ++i8) {
      for (int j = 0; j <= i8; ++j) h[i8][j] += J[i8] * J[j];
      bb[i8] += J[i8] * r;
    }
    ss += r * r;
  }
#endif
  for (int i8 = 0; i8 < 8; ++i8) {
    b(i8) = bb[i8];
    for (int j = 0; j <= i8; ++j) H(i8, j) = H(j, i8) = h[i8][j];
  }
  return static_cast<int>(m);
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
    // The pixels x of [xa, xb] but [ia, ib) (when xa ≤ ia ≤ xb and ia < ib; pixel ib itself is tested
    // even beyond xb), in order; two per SIMD vector, each by the same operations as alone.
    const double cx = p.c.x(), Fmax = max_F + 0.2, dmax = band_px + 0.5;
    auto test = [&](int x) {
      const double u1 = x - cx;
      const double w1 = p.q0 * u1 + p.q1 * u2, w2 = p.q1 * u1 + p.q2 * u2;
      const double gg = std::sqrt(w1 * w1 + w2 * w2);
      const double F = u1 * w1 + u2 * w2 - 1.0;
      if (!(gg > 1e-9 && F > -1.0 && F <= Fmax)) return;
      const double rho = std::sqrt(1.0 + F);
      if (std::abs((rho - 1.0) * rho / gg) <= dmax)
        pixels.push_back({static_cast<float>(x), static_cast<float>(y), static_cast<float>(row[x])});
    };
    auto run = [&](int from, int to) {
      int x = from;
#if CV_SIMD128_64F
      using V = cv::v_float64x2;
      const V vcx = cv::v_setall_f64(cx), vu2 = cv::v_setall_f64(u2), vq0 = cv::v_setall_f64(p.q0),
              vq1 = cv::v_setall_f64(p.q1), vq2 = cv::v_setall_f64(p.q2), one = cv::v_setall_f64(1.0),
              eps = cv::v_setall_f64(1e-9), lowF = cv::v_setall_f64(-1.0), highF = cv::v_setall_f64(Fmax),
              vd = cv::v_setall_f64(dmax);
      for (; x + 1 <= to; x += 2) {
        const V u1 = V(static_cast<double>(x), static_cast<double>(x + 1)) - vcx;
        const V w1 = vq0 * u1 + vq1 * vu2, w2 = vq1 * u1 + vq2 * vu2;
        const V gg = cv::v_sqrt(w1 * w1 + w2 * w2);
        const V F = u1 * w1 + vu2 * w2 - one;
        const V rho = cv::v_sqrt(one + F);
        const V keep = (gg > eps) & (F > lowF) & (F <= highF) & (cv::v_abs((rho - one) * rho / gg) <= vd);
        const int mask = cv::v_signmask(keep);
        for (int l = 0; l < 2; ++l)
          if ((mask >> l) & 1)
            pixels.push_back({static_cast<float>(x + l), static_cast<float>(y), static_cast<float>(row[x + l])});
      }
#endif
      for (; x <= to; ++x) test(x);
    };
    if (ia < ib && ia >= xa && ia <= xb) {
      run(xa, ia - 1);
      run(ib, std::max(ib, xb));
    } else {
      run(xa, xb);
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
