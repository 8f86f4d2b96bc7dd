// Steps 4 and 5 of the detector: reading the code ring through the affine frame or
// the full homography, its geometry, and the perspective-corrected centre (README.md).
#include "vision/targets/detector.hpp"

#include "vision/targets/pencil_fit.hpp"
#include "vision/targets/ray_edges.hpp"
#include "vision/targets/ring_geometry.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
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
// Band width (px per unit of r, at its thinnest) over the edge blur beyond which the
// band keeps its ink level within 0.5 % wherever it is sampled (bandAttenuation()).
constexpr double kThickBand = 8.0;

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

bool RingTargetDetector::decodeRing(const cv::Mat& grey, const RingMap& map, double ground, double contrast,
                                    double sign, std::uint32_t& segments_out, double& phase_out,
                                    double& margin_out, const char*& reason) {
  const int N = options_.bits, S = 8, M = N * S;
  profile_.resize(static_cast<std::size_t>(M));
  static constexpr double kRadii[3] = {2.3, 2.5, 2.7};
  for (int j = 0; j < M; ++j) {
    const Eigen::Vector2d& u = profileDir(j, M);  // (cos, sin) of 2π·j/M
    const double cs = u.x(), sn = u.y();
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
    const Eigen::Vector2d& u = rayDir(i, nout);  // (cos, sin) of 2π·(i + 0.5)/nout
    const Eigen::Vector2d p = map.at(kOutsideRing, u.x(), u.y());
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

bool RingTargetDetector::readRing(const cv::Mat& grey, const Ellipse& e, const Levels& lv, double sign,
                                  const RingMap& map, RingRead& rr) {
  geometry_failed_ = false;
  if (!decodeRing(grey, map, lv.ground, lv.contrast, sign, rr.segments, rr.phase, rr.margin, rr.why)) return false;
  rr.id = book_.idOf(smallestRotation(book_.wordOf(rr.segments), options_.bits));
  if (!rr.id) {
    rr.why = "ring reads as an invalid code";
    return false;
  }
  ringEdges(grey, e, map, lv.mid(), sign, rr.segments, rr.phase);
  if (const char* bad = checkRingRadii()) {
    rr.why = bad;
    geometry_failed_ = true;
    return false;
  }
  return true;
}

bool RingTargetDetector::readCode(const cv::Mat& grey, const Ellipse& e, const Levels& lv, double sign, bool fast,
                                  RingRead& rr) {
  // First in the affine (ellipse-normalised) frame; when that fails, through
  // the full homography from the dot's and the ring's ellipses (pencilFromRays):
  // under strong perspective the ring is neither centred on the dot's ellipse
  // nor uniform in angle in the affine frame.
  rr.map = RingMap::affine(e);
  const RingMap affine = rr.map;
  bool read = readRing(grey, e, lv, sign, affine, rr);
  const bool steep = e.a > kSteepAxisRatio * e.b;
  if ((read && !steep) || fast) return read;
  const auto m = pencilFromRays(grey, e, lv.mid(), sign);
  if (!m) return read;
  const auto hm = RingMap::fromPencil(e, *m);
  if (!hm) return read;
  const RingRead first = rr;
  const bool affine_read = read, first_geometry = geometry_failed_;
  const auto code = [&](std::uint32_t segments) { return smallestRotation(book_.wordOf(segments), options_.bits); };
  read = readRing(grey, e, lv, sign, *hm, rr);
  if (read && affine_read && code(rr.segments) != code(first.segments)) {
    rr.why = "ring reads as another code through the homography";
    return false;
  }
  if (read) {
    rr.map = *hm;
    rr.m0 = *m;
    return true;
  }
  if (affine_read && geometry_failed_) {
    // Seen steeply, the affine frame bends the arcs: an arc of another N can
    // pass there; its geometry through the full homography decides.
    return false;
  }
  if (affine_read) {  // the homography's read failed otherwise: the affine one stands (its ring edges again)
    rr = first;
    return readRing(grey, e, lv, sign, affine, rr);
  }
  // Report the affine frame's reason.
  rr.why = first.why;
  rr.margin = first.margin;
  geometry_failed_ = first_geometry;
  return false;
}

RingTargetDetector::Rejection RingTargetDetector::ringRejection(const RingRead& rr) const {
  if (geometry_failed_) return {&RejectCounts::geometry, rr.why};
  if (std::string_view(rr.why) == "ring reads as an invalid code") return {&RejectCounts::invalid_code, rr.why};
  if (rr.margin < options_.min_code_margin) return {&RejectCounts::ambiguous, rr.why};
  return {&RejectCounts::ring, rr.why};
}

}  // namespace stewart::vision::targets
