#include "vision/targets/detector.hpp"

#include "kinematics/small_math.hpp"

#include "vision/targets/ring_geometry.hpp"

#include <opencv2/imgproc.hpp>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string_view>

namespace stewart::vision::targets {
namespace {


// Fraction of its ink level the code band (2r … 3r) keeps at the decoding radii
// 2.3/2.5/2.7 under a Gaussian edge blur s (px), from the band's width across its
// edges in the image at angle φ (≥ 0.25: a band lost in the blur reads as ground).
double bandAttenuation(const RingMap& map, double phi, double s) {
  Eigen::Vector2d t = map.at(2.5, phi + 0.02) - map.at(2.5, phi - 0.02);
  const double tn = t.norm();
  if (!(tn > 0) || !(s > 0)) return 1.0;
  t /= tn;
  const Eigen::Vector2d w = map.at(3.0, phi) - map.at(2.0, phi);
  const double W = std::abs(w.x() * t.y() - w.y() * t.x());
  auto Phi = [](double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); };
  double a = 0;
  for (const double f : {0.3, 0.5, 0.7}) a += Phi(f * W / s) + Phi((1 - f) * W / s) - 1.0;
  return std::max(0.25, a / 3);
}

// Axis ratio a/b beyond which (60° of tilt) an affine read of the ring must be
// confirmed through the full homography (the ring's geometry checked there).
constexpr double kSteepAxisRatio = 2.0;
// TargetDetection::id of a dot whose ring did not read, between collect() and resolve().
constexpr int kUnreadRing = 0;
// Radius (units of r) of the circle outside the code ring that must be ground.
constexpr double kOutsideRing = 3.55;
// Edge blur (px) assumed for bandAttenuation() when the grey-level dot fit gives none.
constexpr double kDefaultEdgeBlurPx = 0.9;
// Band width (px per unit of r, at its thinnest) over the edge blur beyond which the
// band keeps its ink level within 0.5 % wherever it is sampled (bandAttenuation()).
constexpr double kThickBand = 8.0;

Eigen::Vector2d unit(double phi) { return {std::cos(phi), std::sin(phi)}; }

// unit(2π·(i + 0.5)/n), i < n: the directions of n rays, computed once per n and thread.
const Eigen::Vector2d& rayDir(int i, int n) {
  thread_local std::vector<std::vector<Eigen::Vector2d>> tables;
  if (static_cast<std::size_t>(n) >= tables.size()) tables.resize(static_cast<std::size_t>(n) + 1);
  std::vector<Eigen::Vector2d>& t = tables[static_cast<std::size_t>(n)];
  if (t.empty())
    for (int k = 0; k < n; ++k) t.push_back(unit(kTwoPi * (k + 0.5) / n));
  return t[static_cast<std::size_t>(i)];
}

// Mean grey level on a circle of normalised radius rho (n samples).
double ringMean(const cv::Mat& g, const Ellipse& e, double rho, int n) {
  const Eigen::Matrix2d A = e.A();
  double s = 0;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d p = e.centre + rho * (A * rayDir(i, n));
    s += sampleBilinear(g, p.x(), p.y());
  }
  return s / n;
}

// Half extents of the ellipse scaled by s.
void halfExtent(const Ellipse& e, double s, double& hx, double& hy) {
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
// crossing) to the other; the crossing nearest to rho_expect. d is the image
// vector of the normalised unit direction. window > 0: only a crossing within
// `window` of rho_expect is wanted — the samples outside are skipped (the grid
// stays that of [rho0, rho1], so the result is the full search's whenever its
// crossing lies within the window, and false otherwise).
bool findEdge(const cv::Mat& g, const Eigen::Vector2d& c, const Eigen::Vector2d& d, double rho0, double rho1,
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
  double prev_r = r;
  double prev_s = sign * (sample(r) - level);
  bool found = false;
  double best = 0;
  for (r += dr; r <= rho1 + 1e-12; r += dr) {
    const double s = sign * (sample(r) - level);
    if (prev_s > 0 && s <= 0) {
      const double x = prev_r + (r - prev_r) * prev_s / (prev_s - s);
      if (!found || std::abs(x - rho_expect) < std::abs(best - rho_expect)) best = x;
      found = true;
    }
    prev_r = r;
    prev_s = s;
  }
  if (window > 0 && found && std::abs(best - rho_expect) > window) found = false;
  rho_out = best;
  return found;
}

// Gauss–Newton fit of the pencil C(ρ) = C₁ − (ρ² − 1)·m·mᵀ of concentric plane
// circles to edge points q (ellipse-normalised frame) at plane radii rho (units
// of r); m starts from its value on entry. false: ill-conditioned (arcs too short).
bool fitPencil(const std::vector<Eigen::Vector2d>& pts, const std::vector<double>& rhos, Eigen::Vector3d& m,
               Eigen::Matrix3d& JtJ, double& ss) {
  const std::size_t n = pts.size();
  for (int it = 0; it < 6; ++it) {
    JtJ.setZero();
    Eigen::Vector3d Jtr = Eigen::Vector3d::Zero();
    ss = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector3d q(pts[i].x(), pts[i].y(), 1.0);
      const double rho = rhos[i], k = rho * rho - 1.0, mq = m.dot(q);
      const double res = (q.x() * q.x() + q.y() * q.y() - 1.0 - k * mq * mq) / (2.0 * rho);
      const Eigen::Vector3d J = (-2.0 * k * mq / (2.0 * rho)) * q;
      JtJ += J * J.transpose();
      Jtr += J * res;
      ss += res * res;
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(JtJ);
    if (!(es.eigenvalues()(0) > 1e-6 * es.eigenvalues()(2))) return false;
    m -= es.eigenvectors() * es.eigenvalues().cwiseInverse().asDiagonal() * es.eigenvectors().transpose() * Jtr;
  }
  return std::isfinite(m.squaredNorm());
}

}  // namespace

RingMap RingMap::affine(const Ellipse& e) {
  RingMap r;
  r.G.setIdentity();
  r.G.topLeftCorner<2, 2>() = e.A();
  r.G.topRightCorner<2, 1>() = e.centre;
  return r;
}

std::optional<RingMap> RingMap::fromPencil(const Ellipse& e, const Eigen::Vector3d& m) {
  // The plane (units of r) → normalised-frame homography H preserves the dot's
  // conic (Hᵀ·diag(1,1,−1)·H = diag(1,1,−1)) and maps the plane centre to the pole
  // of m: H·e₃ = v = (−m₁, −m₂, m₃)/√(m₃² − m₁² − m₂²). Up to a rotation about the
  // plane normal (irrelevant: the decoder searches the phase) H is the "boost"
  // [[I + (γ − 1)·û·ûᵀ, u], [uᵀ, γ]] with v = (u, γ).
  const double norm2 = m.z() * m.z() - m.x() * m.x() - m.y() * m.y();
  if (!(norm2 > 0.25)) return std::nullopt;
  const Eigen::Vector3d v = Eigen::Vector3d(-m.x(), -m.y(), m.z()) / std::sqrt(norm2) * (m.z() > 0 ? 1.0 : -1.0);
  const Eigen::Vector2d u = v.head<2>();
  const double gamma = std::sqrt(1.0 + u.squaredNorm());
  Eigen::Matrix3d B = Eigen::Matrix3d::Identity();
  if (u.squaredNorm() > 0) B.topLeftCorner<2, 2>() += (gamma - 1.0) / u.squaredNorm() * (u * u.transpose());
  B.topRightCorner<2, 1>() = u;
  B.bottomLeftCorner<1, 2>() = u.transpose();
  B(2, 2) = gamma;
  RingMap r = affine(e);
  r.G = r.G * B;
  return r;
}

RingTargetDetector::RingTargetDetector(const DetectorOptions& options)
    : options_(options), book_(options.bits, options.scheme) {
  pts_.reserve(256);
  dot_pixels_.reserve(4096);
  profile_.reserve(512);
  found_.reserve(256);
  out_.reserve(256);
}

void RingTargetDetector::findCandidates(const cv::Mat& grey, Polarity polarity) {
  const int dec = options_.decimation > 0
                      ? std::min(options_.decimation, 2)
                      : (grey.total() >= 1000000 && options_.min_dot_diameter_px >= 14 ? 2 : 1);
  const cv::Mat* src = dec == 2 ? &small_ : &grey;
  // The reduced image and the local mean serve both polarities of one collect().
  if (dec == 2 && !mean_ready_) cv::resize(grey, small_, cv::Size(grey.cols / 2, grey.rows / 2), 0, 0, cv::INTER_AREA);
  const double dmin = options_.min_dot_diameter_px / dec, dmax = options_.max_dot_diameter_px / dec;
  int win = static_cast<int>(std::lround(2.5 * dmax)) | 1;
  win = std::clamp(win, 7, 255);
  // The box mean over `win` px is smooth at the scale of the window: it is taken
  // on src reduced f× (window win/f ≥ 9, f ≤ win/8) and interpolated back, which
  // costs a fraction of the full-resolution box filter.
  int f = 1;
  while (f < 8 && win >= 16 * f && src->cols >= 64 * f && src->rows >= 64 * f) f *= 2;
  if (!mean_ready_ && f == 1) {
    cv::blur(*src, mean_, cv::Size(win, win), cv::Point(-1, -1), cv::BORDER_REPLICATE);
  } else if (!mean_ready_) {  // exact factors (f×f blocks from the top left): shifts by multiples of f·dec give the same mean
    const int tw = src->cols / f, th = src->rows / f;
    cv::resize((*src)(cv::Rect(0, 0, tw * f, th * f)), tiny_, cv::Size(tw, th), 0, 0, cv::INTER_AREA);
    const int wt = std::max(3, (win / f) | 1);
    cv::blur(tiny_, tiny_mean_, cv::Size(wt, wt), cv::Point(-1, -1), cv::BORDER_REPLICATE);
    cv::resize(tiny_mean_, up_, cv::Size(tw * f, th * f), 0, 0, cv::INTER_LINEAR);
    cv::copyMakeBorder(up_, mean_, 0, src->rows - th * f, 0, src->cols - tw * f, cv::BORDER_REPLICATE);
  }
  mean_ready_ = true;
  const double off = options_.threshold_offset > 0 ? options_.threshold_offset : std::max(4.0, options_.min_contrast / 3);
  if (polarity == Polarity::Light) {
    cv::add(mean_, cv::Scalar(off), thresh_);
    cv::compare(*src, thresh_, mask_, cv::CMP_GT);
  } else {
    cv::subtract(mean_, cv::Scalar(off), thresh_);
    cv::compare(*src, thresh_, mask_, cv::CMP_LT);
  }
  // Outer boundaries of every component, also of those inside another's hole
  // (RETR_CCOMP puts them at the top level; hole boundaries have a parent).
  cv::findContours(mask_, contours_, hierarchy_, cv::RETR_CCOMP, cv::CHAIN_APPROX_NONE);
  addComponents(*src, contours_, dec, dmin, dmax, polarity, true, cv::Point(0, 0));
}

// Filters the outer contours of a threshold mask into dot candidates. A
// component large enough to be a dot merged with its code ring (blur closes the
// gap) is also split once by Otsu's threshold within its bounding box.
void RingTargetDetector::addComponents(const cv::Mat& src, const std::vector<std::vector<cv::Point>>& contours,
                                       int dec, double dmin, double dmax, Polarity polarity, bool allow_split,
                                       cv::Point offset) {
  for (std::size_t ci = 0; ci < contours.size(); ++ci) {
    if (allow_split && hierarchy_[ci][3] >= 0) continue;  // a hole's boundary
    const auto& c = contours[ci];
    const cv::Rect box = cv::boundingRect(c);
    const int w = box.width, h = box.height;
    if (!allow_split && offset != cv::Point(0, 0) && w >= split_parent_.width - 2 && h >= split_parent_.height - 2)
      continue;  // the split did not split: the parent was already considered
    const int big = std::max(w, h), lit = std::min(w, h);
    if (big < 0.7 * dmin || lit < 2) continue;
    // Green's-theorem moments of the boundary polygon (through the boundary
    // pixels' centres); by Pick's theorem the pixel count is A + B/2 + 1.
    const cv::Moments mo = cv::moments(c);
    const double area = mo.m00 + 0.5 * static_cast<double>(c.size()) + 1.0;
    const double fill = area / (static_cast<double>(w) * h);
    const bool dot_like = big <= 1.3 * dmax + 2 && big <= (options_.max_axis_ratio * 1.3) * lit + 2 &&
                          fill >= 0.35 && fill <= 1.0;
    if (allow_split && big <= 3.3 * (1.3 * dmax + 2) && big >= 2 * dmin) {
      const cv::Rect roi(offset.x + box.x, offset.y + box.y, w, h);
      split_parent_ = roi;
      cv::threshold(src(roi), split_mask_, 0, 255,
                    (polarity == Polarity::Light ? cv::THRESH_BINARY : cv::THRESH_BINARY_INV) | cv::THRESH_OTSU);
      cv::findContours(split_mask_, split_contours_, split_hierarchy_, cv::RETR_CCOMP, cv::CHAIN_APPROX_NONE);
      split_parts_.clear();
      for (std::size_t k = 0; k < split_contours_.size(); ++k)
        if (split_hierarchy_[k][3] < 0) split_parts_.push_back(std::move(split_contours_[k]));
      addComponents(src, split_parts_, dec, dmin, dmax, polarity, false, roi.tl());
    }
    if (!dot_like || !(mo.m00 > 0)) continue;
    const double mx = mo.m10 / mo.m00, my = mo.m01 / mo.m00;
    Eigen::Matrix2d C;
    C << mo.mu20 / mo.m00, mo.mu11 / mo.m00, mo.mu11 / mo.m00, mo.mu02 / mo.m00;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(C);
    if (!(es.eigenvalues()(0) > 0)) continue;
    Ellipse e;
    e.centre = Eigen::Vector2d((mx + offset.x) * dec + 0.5 * (dec - 1), (my + offset.y) * dec + 0.5 * (dec - 1));
    // The polygon runs through boundary pixel centres: add half a pixel.
    e.a = (2 * std::sqrt(es.eigenvalues()(1)) + 0.5) * dec;
    e.b = (2 * std::sqrt(es.eigenvalues()(0)) + 0.5) * dec;
    const Eigen::Vector2d major = es.eigenvectors().col(1);
    e.theta = std::atan2(major.y(), major.x());
    cand_.push_back(e);
    cand_pol_.push_back(polarity);
  }
}

bool RingTargetDetector::fitDot(const cv::Mat& grey, Ellipse& e, double level, double sign, int rays_wanted,
                                double& rms, int& n, double step_px, double window) {
  const int rays = std::max(16, rays_wanted);
  const int iterations = 1;
  for (int it = 0; it < iterations; ++it) {
    pts_.clear();
    const Eigen::Matrix2d A = e.A();
    for (int i = 0; i < rays; ++i) {
      const Eigen::Vector2d d = A * rayDir(i, rays);
      double rho;
      if (findEdge(grey, e.centre, d, 0.45, 1.6, level, sign, 1.0, step_px, rho, window)) pts_.push_back(e.centre + rho * d);
    }
    if (pts_.size() < static_cast<std::size_t>(0.8 * rays)) return false;
    const EllipseFit f = fitEllipse(pts_);
    if (!f.ok) return false;
    const Ellipse& ne = f.ellipse;
    if (ne.a > 1.6 * e.a || ne.b < 0.6 * e.b || (ne.centre - e.centre).norm() > 0.5 * e.b + 1.0) return false;
    if (ne.a > options_.max_axis_ratio * ne.b) return false;
    e = ne;
    rms = f.rms_residual;
    n = static_cast<int>(pts_.size());
  }
  return true;
}

bool RingTargetDetector::decodeRing(const cv::Mat& grey, const RingMap& map, double ground, double contrast,
                                    double sign, std::uint32_t& segments_out, double& phase_out,
                                    double& margin_out, const char*& reason) {
  const int N = options_.bits, S = 8, M = N * S;
  profile_.resize(static_cast<std::size_t>(M));
  static constexpr double kRadii[3] = {2.3, 2.5, 2.7};
  for (int j = 0; j < M; ++j) {
    const double phi = kTwoPi * j / M, cs = std::cos(phi), sn = std::sin(phi);
    double s = 0;
    for (const double r : kRadii) {
      const Eigen::Vector2d p = map.at(r, cs, sn);
      s += sampleBilinear(grey, p.x(), p.y());
    }
    profile_[static_cast<std::size_t>(j)] = static_cast<float>(sign * (s / 3 - ground) / contrast);
  }
  double best_score = -1e9, best_thr = 0, best_lo = 0, best_hi = 0;
  int best_p = 0;
  double m[16], sorted[16];
  for (int p = 0; p < S; ++p) {
    for (int k = 0; k < N; ++k) {
      double s = 0;
      for (int i = 2; i < S - 2; ++i) s += profile_[static_cast<std::size_t>((p + k * S + i) % M)];
      m[k] = s / (S - 4);
      sorted[k] = m[k];
    }
    std::sort(sorted, sorted + N);
    for (int i = 0; i + 1 < N; ++i) {
      const double gap = sorted[i + 1] - sorted[i];
      const double spread = std::max(sorted[i] - sorted[0], sorted[N - 1] - sorted[i + 1]);
      const double score = gap - spread;
      if (score > best_score) {
        best_score = score;
        best_p = p;
        best_thr = 0.5 * (sorted[i] + sorted[i + 1]);
        double lo = 0, hi = 0;
        for (int q = 0; q <= i; ++q) lo += sorted[q];
        for (int q = i + 1; q < N; ++q) hi += sorted[q];
        best_lo = lo / (i + 1);
        best_hi = hi / (N - 1 - i);
      }
    }
  }
  margin_out = best_score;
  if (best_score < options_.min_code_margin) {
    reason = "ambiguous ring: the segment levels do not split into two clear groups";
    return false;
  }
  if (std::abs(best_lo) > 0.2 || best_hi < 0.6) {
    reason = "not a code ring: segment levels are not ground and ink";
    return false;
  }
  std::uint32_t seg = 0;
  for (int k = 0; k < N; ++k) {
    double s = 0;
    for (int i = 2; i < S - 2; ++i) s += profile_[static_cast<std::size_t>((best_p + k * S + i) % M)];
    if (s / (S - 4) > best_thr) seg |= 1u << k;
  }
  segments_out = seg;
  phase_out = kTwoPi * best_p / M;
  // Outside the ring (3.5 r) the ground must come back on most of the circle.
  int ok = 0;
  const int nout = 48;
  for (int i = 0; i < nout; ++i) {
    const Eigen::Vector2d p = map.at(kOutsideRing, kTwoPi * (i + 0.5) / nout);
    if (std::abs(sign * (sampleBilinear(grey, p.x(), p.y()) - ground) / contrast) < 0.3) ++ok;
  }
  if (ok < 0.8 * nout) {
    reason = "no ground outside the code ring";
    return false;
  }
  // The ring's own geometry: its arcs must begin and end on the boundaries of N
  // equal segments (a target of another N can read as a valid N-bit code).
  ringTransitions(map, best_p, seg);
  if (const char* why = checkSegmentGeometry(transitions_, N)) {
    reason = why;
    geometry_failed_ = true;
    return false;
  }
  return true;
}

void RingTargetDetector::ringTransitions(const RingMap& map, int phase_sample, std::uint32_t segments) {
  // Measured on the profile divided by the band's blur attenuation (where a steep
  // view makes the band a few pixels thin, its ink level drops and the arcs' ends
  // would cross a common mid level inside the arcs), at the mid level between the
  // two groups of that profile.
  // (Not needed where the band is thick against the blur all around.)
  const int S = 8, M = options_.bits * S;
  const Eigen::Matrix2d Gl = map.G.topLeftCorner<2, 2>() / map.G(2, 2);
  const bool thin = Eigen::JacobiSVD<Eigen::Matrix2d>(Gl).singularValues()(1) < kThickBand * edge_blur_px_;
  corrected_.resize(static_cast<std::size_t>(M));
  double lo = 0, hi = 0;
  int nlo = 0, nhi = 0;
  for (int j = 0; j < M; ++j) {
    const double v = thin ? profile_[static_cast<std::size_t>(j)] / bandAttenuation(map, kTwoPi * j / M, edge_blur_px_)
                          : profile_[static_cast<std::size_t>(j)];
    corrected_[static_cast<std::size_t>(j)] = static_cast<float>(v);
    const int k = ((j - phase_sample + M) % M) / S, i = ((j - phase_sample + M) % M) % S;
    if (i < 2 || i >= S - 2) continue;
    if ((segments >> k) & 1u) { hi += v; ++nhi; } else { lo += v; ++nlo; }
  }
  const double level = 0.5 * ((nlo ? lo / nlo : 0.0) + (nhi ? hi / nhi : 1.0));
  profileTransitions(corrected_.data(), M, 0.0, level, transitions_);
}

bool RingTargetDetector::ringEdges(const cv::Mat& grey, const Ellipse& e, const RingMap& map, double level,
                                   double sign, std::uint32_t segments, double phase) {
  const int N = options_.bits;
  const Eigen::Matrix2d Ai = e.A().inverse();
  static constexpr double kFrac[3] = {0.3, 0.5, 0.7};
  pts_.clear();
  pencil_k_.clear();
  plane_r_.clear();
  const Eigen::Matrix3d Gi = map.G.inverse();
  // Radial plane lines map to image lines through the image of the centre, c₀.
  const Eigen::Vector2d c0 = map.at(0.0, 0.0);
  for (int edge = 1; edge <= 2; ++edge) {
    for (int k = 0; k < N; ++k) {
      if (!((segments >> k) & 1u)) continue;
      for (const double f : kFrac) {
        const double phi = phase + kTwoPi * (k + f) / N;
        const Eigen::Vector2d d = map.at(3.0, phi) - c0;
        const double len = d.norm();
        if (!(len > 1e-9)) continue;
        auto t = [&](double rho) { return (map.at(rho, phi) - c0).norm() / len; };
        double rho;
        const bool found = edge == 1 ? findEdge(grey, c0, d, t(1.55), t(2.5), level, -sign, t(2.0), 0.35, rho)
                                     : findEdge(grey, c0, d, t(2.5), t(3.45), level, sign, 1.0, 0.35, rho);
        if (!found) continue;
        const Eigen::Vector2d p = c0 + rho * d;
        pts_.push_back(Ai * (p - e.centre));  // normalised coordinates
        pencil_k_.push_back(edge == 1 ? 2.0 : 3.0);
        const Eigen::Vector3d x = Gi * Eigen::Vector3d(p.x(), p.y(), 1.0);
        plane_r_.push_back((edge == 1 ? 1.0 : -1.0) * x.head<2>().norm() / x.z());  // sign: inner / outer
      }
    }
  }
  return pts_.size() >= 8;
}

const char* RingTargetDetector::checkRingRadii() const {
  // The filled arcs must span 2r … 3r (median over their rays): a dot beside an
  // arc of another width or radius (text, clutter) is no code ring.
  double in[64], out[64];
  int ni = 0, no = 0;
  for (const double r : plane_r_) {
    if (r > 0 && ni < 64) in[ni++] = r;
    if (r < 0 && no < 64) out[no++] = -r;
  }
  if (ni < 2 || no < 2) return "code ring edges not found";
  int off = 0;  // and most of the rays on their own
  for (int i = 0; i < ni; ++i) off += std::abs(in[i] - 2.0) > 0.35;
  for (int i = 0; i < no; ++i) off += std::abs(out[i] - 3.0) > 0.35;
  if (off > 0.25 * (ni + no)) return "ring arcs do not span 2 to 3 dot radii";
  std::nth_element(in, in + ni / 2, in + ni);
  std::nth_element(out, out + no / 2, out + no);
  if (std::abs(in[ni / 2] - 2.0) > 0.3 || std::abs(out[no / 2] - 3.0) > 0.3)
    return "ring arcs do not span 2 to 3 dot radii";
  return nullptr;
}

std::optional<Eigen::Vector3d> RingTargetDetector::pencilFromRays(const cv::Mat& grey, const Ellipse& e, double level,
                                                                  double sign) {
  // Code-agnostic: inner (ground → ink) and outer (ink → ground) ring edges on
  // rays of the affine frame; rays over empty segments find no pair and drop out.
  const Eigen::Matrix2d A = e.A();
  const int rays = 48;
  pts_.clear();
  pencil_k_.clear();
  for (int i = 0; i < rays; ++i) {
    const Eigen::Vector2d u = rayDir(i, rays), d = A * u;
    double r_in, r_out;
    if (!findEdge(grey, e.centre, d, 1.3, 2.8, level, -sign, 2.0, 0.35, r_in)) continue;
    if (!findEdge(grey, e.centre, d, std::max(2.2, r_in + 0.4), 3.9, level, sign, 3.0, 0.35, r_out)) continue;
    if (r_out - r_in > 1.8) continue;
    pts_.push_back(r_in * u);
    pencil_k_.push_back(2.0);
    pts_.push_back(r_out * u);
    pencil_k_.push_back(3.0);
  }
  if (pts_.size() < 12) return std::nullopt;
  Eigen::Vector3d m(0, 0, 1);
  Eigen::Matrix3d JtJ;
  double ss;
  if (!fitPencil(pts_, pencil_k_, m, JtJ, ss)) return std::nullopt;
  // One pass without the outliers (rays along a segment's side, clutter).
  std::vector<double> res(pts_.size());
  for (std::size_t i = 0; i < pts_.size(); ++i) {
    const Eigen::Vector3d q(pts_[i].x(), pts_[i].y(), 1.0);
    const double rho = pencil_k_[i], mq = m.dot(q);
    res[i] = std::abs(q.head<2>().squaredNorm() - 1.0 - (rho * rho - 1.0) * mq * mq) / (2.0 * rho);
  }
  std::vector<double> sorted(res);
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2), sorted.end());
  const double cut = std::max(0.03, 3.0 * sorted[sorted.size() / 2]);
  std::size_t w = 0;
  for (std::size_t i = 0; i < pts_.size(); ++i)
    if (res[i] <= cut) { pts_[w] = pts_[i]; pencil_k_[w] = pencil_k_[i]; ++w; }
  pts_.resize(w);
  pencil_k_.resize(w);
  if (w < 12 || !fitPencil(pts_, pencil_k_, m, JtJ, ss)) return std::nullopt;
  return m;
}

Eigen::Vector2d RingTargetDetector::perspectiveCentre(const Ellipse& e, const Eigen::Vector3d& m0, double dot_var,
                                                      Eigen::Matrix2d& cov) {
  // In the ellipse-normalised frame q = A⁻¹(p − c) the dot is the unit circle,
  // conic C₁ = diag(1, 1, −1). Concentric plane circles of radius ρ (units of r)
  // image to the pencil C(ρ) = C₁ − (ρ² − 1)·m·mᵀ, m ∝ the vanishing line of
  // the target plane (C(ρ) = H⁻ᵀ·diag(1, 1, −ρ²)·H⁻¹). Fit m to the ring's inner
  // (ρ = 2) and outer (ρ = 3) edge points; the image of the circles' centre is
  // the pole of the vanishing line, C₁⁻¹·m, i.e. q = −(m₁, m₂)/m₃.
  const Eigen::Matrix2d A = e.A();
  cov = dot_var * Eigen::Matrix2d::Identity();
  if (pts_.size() < 8) return e.centre;  // ringEdges() of this target found too few
  const std::size_t n = pts_.size();
  Eigen::Vector3d m = m0;
  Eigen::Matrix3d JtJ;
  double ss = 0;
  if (!fitPencil(pts_, pencil_k_, m, JtJ, ss)) return e.centre;  // arcs too short to tell
  if (!(std::abs(m.z()) > 0.5)) return e.centre;
  const Eigen::Vector2d qc(-m.x() / m.z(), -m.y() / m.z());
  if (!(qc.norm() < 0.1)) return e.centre;  // implausible for a target seen in front of the camera
  // Covariance: residual variance through (JᵀJ)⁻¹ and ∂q_c/∂m, mapped by A; plus the dot's.
  const double sigma2 = ss / std::max<double>(1.0, static_cast<double>(n) - 3.0);
  Eigen::Matrix<double, 2, 3> Jq;
  Jq << -1.0 / m.z(), 0.0, m.x() / (m.z() * m.z()), 0.0, -1.0 / m.z(), m.y() / (m.z() * m.z());
  cov += A * (Jq * (sigma2 * JtJ.inverse()) * Jq.transpose()) * A.transpose();
  return e.centre + A * qc;
}

RefineResult RingTargetDetector::refine(const cv::Mat& grey, const Ellipse& guess, Polarity polarity, bool fast) {
  RefineResult r;
  r.polarity = polarity;
  const bool coded = options_.decode;
  const double sign = polarity == Polarity::Dark ? -1.0 : 1.0;
  Ellipse e = guess;
  auto inside = [&](const Ellipse& el) {
    double hx, hy;
    halfExtent(el, coded ? 3.65 : 1.8, hx, hy);
    return el.centre.x() - hx >= 1 && el.centre.y() - hy >= 1 && el.centre.x() + hx <= grey.cols - 2 &&
           el.centre.y() + hy <= grey.rows - 2;
  };
  if (!inside(e)) { ++rejects_.border; r.reason = "target cut by the image border"; return r; }
  double dot = ringMean(grey, e, 0.0, 1) * 0.25 + ringMean(grey, e, 0.3, 8) * 0.75;
  double ground = ringMean(grey, e, 1.5, 32);
  double contrast = sign * (dot - ground);
  if (contrast < options_.min_contrast) { ++rejects_.contrast; r.reason = "contrast too low"; return r; }
  if (!fast) {  // cheap pre-check: most of the gap circle must be on the ground side of the mid level
    const Eigen::Matrix2d A = e.A();
    int ink = 0;
    for (int i = 0; i < 16; ++i) {
      const Eigen::Vector2d p = e.centre + 1.5 * (A * rayDir(i, 16));
      ink += sign * (sampleBilinear(grey, p.x(), p.y()) - 0.5 * (dot + ground)) > 0;
    }
    if (ink > 6) { ++rejects_.gap; r.reason = "no gap around the dot"; return r; }
  }
  double rms = 0;
  int n = 0;
  // Without a good guess, a coarse fit (16 rays, samples every 0.5 px) first: it
  // also rejects most non-dots (e.g. code-ring segments) at a sixth of the cost.
  // Tracking (fast, good guess): one fit with 5/8 of the rays.
  if (!fitDot(grey, e, 0.5 * (dot + ground), sign, fast ? std::max(16, options_.edge_rays * 5 / 8) : 16, rms, n,
              fast ? 0.35 : 0.5)) {
    ++rejects_.edge_fit; r.reason = "no elliptical dot edge"; return r;
  }
  if (!fast) {
    dot = ringMean(grey, e, 0.0, 1) * 0.25 + ringMean(grey, e, 0.3, 8) * 0.75;
    ground = ringMean(grey, e, 1.5, 32);
    contrast = sign * (dot - ground);
    if (contrast < options_.min_contrast) { ++rejects_.contrast; r.reason = "contrast too low"; return r; }
    // The coarse fit leaves the edge within a few percent of ρ = 1: edge points
    // farther than 0.35 from it are outliers, and their samples are skipped.
    if (!fitDot(grey, e, 0.5 * (dot + ground), sign, options_.edge_rays, rms, n, 0.35, 0.35)) {
      ++rejects_.edge_fit; r.reason = "no elliptical dot edge"; return r;
    }
  }
  if (rms > options_.max_edge_rms_px + 0.03 * e.b) { ++rejects_.edge_fit; r.reason = "dot edge is not an ellipse"; return r; }
  // A coded dot below the size range goes on through the concentric test: when it
  // passes, it is a dot that stands there (ring_unread), though never a detection.
  const bool too_small = 2 * e.a < 0.9 * options_.min_dot_diameter_px;
  if ((too_small && !coded) || 2 * e.a > 1.2 * options_.max_dot_diameter_px) {
    ++rejects_.edge_fit; r.reason = "dot size out of range"; return r;
  }
  if (!inside(e)) { ++rejects_.border; r.reason = "target cut by the image border"; return r; }
  // Concentric test: the gap annulus (r … 2r) is uniform ground; and the dot is
  // filled (a glyph with a hole, e.g. a label's "0", is not a dot).
  {
    const Eigen::Matrix2d A = e.A();
    for (int i = 0; i <= 8; ++i) {
      const Eigen::Vector2d p = i == 8 ? e.centre : e.centre + 0.5 * (A * rayDir(i, 8));
      if (std::abs(sign * (sampleBilinear(grey, p.x(), p.y()) - dot) / contrast) > 0.35) {
        ++rejects_.gap; r.reason = "the dot is not filled"; return r;
      }
    }
    const int ng = 48;
    for (int i = 0; i < ng; ++i) {
      const Eigen::Vector2d p = e.centre + 1.5 * (A * rayDir(i, ng));
      if (std::abs(sign * (sampleBilinear(grey, p.x(), p.y()) - ground) / contrast) > 0.3) {
        ++rejects_.gap; r.reason = "gap around the dot is not uniform"; return r;
      }
    }
  }
  if (too_small) {
    ++rejects_.edge_fit;
    r.reason = "dot size out of range";
    r.ring_unread = !fast;
    r.dot = e;
    return r;
  }
  double dot_var = 2.0 * std::max(rms * rms, 1e-6) / n;
  Eigen::Matrix2d dot_cov = dot_var * Eigen::Matrix2d::Identity();
  bool fit_fallback = false;
  edge_blur_px_ = kDefaultEdgeBlurPx;
  if (options_.intensity_fit && !fast) {  // tracking (fast) keeps its 1 ms per frame: edge points only
    const DotFit f = fitDotIntensity(grey, e, ground, dot, dot_pixels_);
    if (f.ok) {
      edge_blur_px_ = f.blur_px;
      e = f.ellipse;
      dot_cov = f.centre_covariance;
      dot_var = 0.5 * dot_cov.trace();
    } else {
      fit_fallback = true;
    }
  }
  TargetDetection& d = r.detection;
  d.centre = e.centre;
  d.covariance = dot_cov;
  d.has_ellipse = true;
  d.ellipse_centre = e.centre;
  d.ellipse_covariance = d.covariance;
  d.semi_major = e.a;
  d.semi_minor = e.b;
  d.angle = e.theta;
  double margin = 1.0;
  if (coded) {
    std::uint32_t seg = 0;
    double phase = 0;
    const char* why = "";
    // First in the affine (ellipse-normalised) frame; when that fails, through
    // the full homography from the dot's and the ring's ellipses (pencilFromRays):
    // under strong perspective the ring is neither centred on the dot's ellipse
    // nor uniform in angle in the affine frame.
    RingMap map = RingMap::affine(e);
    Eigen::Vector3d m0(0, 0, 1);
    std::optional<int> id;
    auto readRing = [&](const RingMap& mp) {
      geometry_failed_ = false;
      if (!decodeRing(grey, mp, ground, contrast, sign, seg, phase, margin, why)) return false;
      id = book_.idOf(smallestRotation(book_.wordOf(seg), options_.bits));
      if (!id) {
        why = "ring reads as an invalid code";
        return false;
      }
      ringEdges(grey, e, mp, 0.5 * (dot + ground), sign, seg, phase);
      if (const char* bad = checkRingRadii()) {
        why = bad;
        geometry_failed_ = true;
        return false;
      }
      return true;
    };
    bool read = readRing(map);
    const std::uint32_t affine_seg = seg;
    const bool steep = e.a > kSteepAxisRatio * e.b;
    if ((!read || steep) && !fast) {
      if (const auto m = pencilFromRays(grey, e, 0.5 * (dot + ground), sign)) {
        if (const auto hm = RingMap::fromPencil(e, *m)) {
          const bool affine_read = read;
          const char* first_why = why;
          const double first_margin = margin;
          const bool first_geometry = geometry_failed_;
          const std::optional<int> first_id = id;
          read = readRing(*hm);
          if (read && affine_read &&
              smallestRotation(book_.wordOf(seg), options_.bits) !=
                  smallestRotation(book_.wordOf(affine_seg), options_.bits)) {
            read = false;
            why = "ring reads as another code through the homography";
          } else if (read) {
            map = *hm;
            m0 = *m;
          } else if (affine_read && geometry_failed_) {
            // Seen steeply, the affine frame bends the arcs: an arc of another N can
            // pass there; its geometry through the full homography decides.
          } else if (affine_read) {  // the homography's read failed otherwise: the affine one stands
            seg = affine_seg;
            id = first_id;
            margin = first_margin;
            geometry_failed_ = false;
            read = readRing(map);
          } else {  // report the affine frame's reason
            why = first_why;
            margin = first_margin;
            geometry_failed_ = first_geometry;
          }
        }
      }
    }
    if (!read) {
      r.ring_unread = true;
      r.dot = e;
      if (geometry_failed_) ++rejects_.geometry;
      else if (std::string_view(why) == "ring reads as an invalid code") ++rejects_.invalid_code;
      else if (margin < options_.min_code_margin) ++rejects_.ambiguous;
      else ++rejects_.ring;
      r.reason = why;
      return r;
    }
    d.id = *id;
    d.code = smallestRotation(book_.wordOf(seg), options_.bits);
    d.family = familyOf(options_.scheme);
    if (options_.correct_perspective) {
      Eigen::Matrix2d cov;
      d.centre = perspectiveCentre(e, m0, dot_var, cov);
      d.covariance = cov;
    }
  } else {
    d.id = -1;
    d.code = 0;
    d.family = TargetFamily::PlainDot;
  }
  const double fit_q = std::clamp(1.0 - rms / (options_.max_edge_rms_px + 0.03 * e.b), 0.0, 1.0);
  d.quality = fit_q * std::clamp(margin, 0.0, 1.0);
  if (coded && d.quality < options_.min_quality) { ++rejects_.ambiguous; r.reason = "weak fit and code split"; return r; }
  r.dot = e;
  r.dot_level = dot;
  r.ground_level = ground;
  r.ok = true;
  rejects_.dot_fit_fallbacks += fit_fallback;
  return r;
}

const Detections& RingTargetDetector::detect(const cv::Mat& grey) {
  return detect(grey, cv::Rect(0, 0, grey.cols, grey.rows));
}

const Detections& RingTargetDetector::detect(const cv::Mat& grey_full, const cv::Rect& roi_in) {
  rejects_ = RejectCounts{};
  found_.clear();
  collect(grey_full, roi_in, found_);
  return resolve(found_);
}

void RingTargetDetector::collect(const cv::Mat& grey_full, const cv::Rect& roi_in, Detections& found) {
  if (grey_full.empty() || grey_full.type() != CV_8UC1 || !book_.size()) return;
  const cv::Rect roi = roi_in & cv::Rect(0, 0, grey_full.cols, grey_full.rows);
  if (roi.width < 8 || roi.height < 8) return;
  const cv::Mat grey = grey_full(roi);
  cand_.clear();
  cand_pol_.clear();
  mean_ready_ = false;
  if (options_.polarity != Polarity::Dark) findCandidates(grey, Polarity::Light);
  if (options_.polarity != Polarity::Light) findCandidates(grey, Polarity::Dark);
  rejects_.candidates += static_cast<int>(cand_.size());
  const std::size_t first = found.size();
  for (std::size_t i = 0; i < cand_.size(); ++i) {
    // A candidate on the dot of a target already found from another candidate
    // (e.g. the split of a dot merged with its ring) would refine to the same dot.
    const Eigen::Vector2d c = cand_[i].centre + Eigen::Vector2d(roi.x, roi.y);
    bool same = false;
    for (std::size_t k = first; k < found.size() && !same; ++k)
      same = (found[k].ellipse_centre - c).norm() < 0.5 * found[k].semi_minor;
    if (same) { ++rejects_.duplicate; continue; }
    RefineResult r = refine(grey, cand_[i], cand_pol_[i]);
    if (!r.ok && r.ring_unread) {  // kept for resolve() only (id kUnreadRing)
      TargetDetection u;
      u.id = kUnreadRing;
      u.quality = -1;
      u.centre = u.ellipse_centre = r.dot.centre + Eigen::Vector2d(roi.x, roi.y);
      u.semi_major = r.dot.a;
      u.semi_minor = r.dot.b;
      u.angle = r.dot.theta;
      found.push_back(u);
    }
    if (!r.ok) continue;
    r.detection.centre += Eigen::Vector2d(roi.x, roi.y);
    r.detection.ellipse_centre += Eigen::Vector2d(roi.x, roi.y);
    found.push_back(r.detection);
  }
}

const Detections& RingTargetDetector::resolve(Detections& found) {
  out_.clear();
  duplicates_.clear();
  // Dots whose rings did not read (e.g. targets of another N) stand where no
  // other target can: a detection inside such a dot's ring, smaller than that
  // dot, is a piece of its ring (a code segment taken for a dot, its "ring" read
  // from the real dot beside it) and is withheld. (A target's own segments
  // beside it are smaller than its dot: they never withhold it.)
  unread_.clear();
  for (const TargetDetection& d : found)
    if (d.id == kUnreadRing) unread_.push_back(d);
  found.erase(std::remove_if(found.begin(), found.end(), [](const TargetDetection& d) { return d.id == kUnreadRing; }),
              found.end());
  // Duplicates (one target found from several candidates): keep the best.
  std::sort(found.begin(), found.end(), [](const TargetDetection& a, const TargetDetection& b) {
    return a.quality > b.quality;
  });
  // Two detections whose rings overlap cannot both be targets (e.g. a code
  // segment of a steeply seen target taken for a dot): both are withheld.
  // (Plain dots have no ring: their neighbours may be close.)
  auto withinRing = [](const TargetDetection& o, const TargetDetection& d, double rho = 3.0) {
    Ellipse e;
    e.centre = o.ellipse_centre;
    e.a = o.semi_major;
    e.b = o.semi_minor;
    e.theta = o.angle;
    return (e.A().inverse() * (d.ellipse_centre - o.ellipse_centre)).norm() < rho;
  };
  conflict_.assign(found.size(), 0);
  for (std::size_t i = 0; i < found.size(); ++i) {
    const TargetDetection& d = found[i];
    bool dup = false;
    for (const TargetDetection& o : out_)
      if ((o.centre - d.centre).norm() < 0.5 * std::max(o.semi_minor, d.semi_minor)) dup = true;
    if (dup) { ++rejects_.duplicate; continue; }
    for (std::size_t j = 0; j < i; ++j) {
      const TargetDetection& o = found[j];
      if (options_.decode && (withinRing(o, d) || withinRing(d, o))) conflict_[i] = conflict_[j] = 1;
    }
    for (const TargetDetection& u : unread_)
      if ((u.ellipse_centre - d.ellipse_centre).norm() >= 0.5 * std::max(u.semi_minor, d.semi_minor) &&
          u.semi_major * u.semi_minor > d.semi_major * d.semi_minor && withinRing(u, d, kOutsideRing))
        conflict_[i] = 1;
    out_.push_back(d);
  }
  // One ID at two places in one image: neither can be trusted (e.g. a foreign
  // target misread, or two printed copies). Both leave the result for duplicateIds(),
  // also when one of them is withheld below (a ring piece still read that ID).
  duplicates_.clear();
  for (const TargetDetection& d : out_) {
    int same = 0;
    for (const TargetDetection& o : out_) same += o.id == d.id;
    if (d.id >= 1 && same > 1) duplicates_.push_back(d);
  }
  rejects_.duplicate_id += static_cast<int>(duplicates_.size());
  std::sort(duplicates_.begin(), duplicates_.end(), [](const TargetDetection& a, const TargetDetection& b) {
    return a.id != b.id ? a.id < b.id : a.centre.x() < b.centre.x();
  });
  std::size_t w = 0;
  for (const TargetDetection& d : out_) {
    if (std::any_of(duplicates_.begin(), duplicates_.end(), [&](const TargetDetection& x) { return x.id == d.id; }))
      continue;
    bool bad = false;
    for (std::size_t i = 0; i < found.size() && !bad; ++i)
      bad = conflict_[i] && found[i].ellipse_centre == d.ellipse_centre && found[i].id == d.id;
    if (bad) { ++rejects_.overlap; continue; }
    out_[w++] = d;
  }
  out_.resize(w);
  std::sort(out_.begin(), out_.end(), [](const TargetDetection& a, const TargetDetection& b) {
    return a.id != b.id ? a.id < b.id : a.centre.x() < b.centre.x();
  });
  return out_;
}

}  // namespace stewart::vision::targets
