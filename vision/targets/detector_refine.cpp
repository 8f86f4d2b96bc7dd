// Steps 2–3 of the detector and refine(), which runs every step on one candidate:
// the dot's levels, its edge-point ellipse (coarse, fine), the concentric test, the
// grey-level ellipse (step 2b), then the ring (detector_ring.cpp) (README.md).
#include "vision/targets/detector.hpp"

#include "vision/targets/ray_edges.hpp"

#include <algorithm>
#include <cmath>

namespace stewart::vision::targets {
namespace {

// Edge blur (px) assumed for bandAttenuation() when the grey-level dot fit gives none.
constexpr double kDefaultEdgeBlurPx = 0.9;

}  // namespace

bool RingTargetDetector::fitDot(const cv::Mat& grey, Ellipse& e, double level, double sign, int rays_wanted,
                                double& rms, int& n, double step_px, double window) {
  const int rays = std::max(16, rays_wanted);
  const std::size_t wanted = static_cast<std::size_t>(0.8 * rays);  // edge points needed
  pts_.clear();
  const Eigen::Matrix2d A = e.A();
  for (int i = 0; i < rays; ++i) {
    const Eigen::Vector2d d = A * rayDir(i, rays);
    double rho;
    if (findEdge(grey, e.centre, d, 0.45, 1.6, level, sign, 1.0, step_px, rho, window)) pts_.push_back(e.centre + rho * d);
    else if (pts_.size() + static_cast<std::size_t>(rays - 1 - i) < wanted) return false;  // too few rays left
  }
  if (pts_.size() < wanted) return false;
  const EllipseFit f = fitEllipse(pts_);
  if (!f.ok) return false;
  const Ellipse& ne = f.ellipse;
  if (ne.a > 1.6 * e.a || ne.b < 0.6 * e.b || (ne.centre - e.centre).norm() > 0.5 * e.b + 1.0) return false;
  if (ne.a > options_.max_axis_ratio * ne.b) return false;
  e = ne;
  rms = f.rms_residual;
  n = static_cast<int>(pts_.size());
  return true;
}

RefineResult RingTargetDetector::rejected(RefineResult r, const Rejection& why) {
  ++(rejects_.*why.counter);
  r.reason = why.reason;
  return r;
}

RingTargetDetector::Levels RingTargetDetector::measureLevels(const cv::Mat& grey, const Ellipse& e, double sign) const {
  Levels lv;
  lv.dot = ringMean(grey, e, 0.0, 1) * 0.25 + ringMean(grey, e, 0.3, 8) * 0.75;
  lv.ground = ringMean(grey, e, 1.5, 32);
  lv.contrast = sign * (lv.dot - lv.ground);
  return lv;
}

RingTargetDetector::Rejection RingTargetDetector::gapPrecheck(const cv::Mat& grey, const Ellipse& e, const Levels& lv,
                                                              double sign) const {
  // Most of the gap circle must be on the ground side of the mid level.
  const Eigen::Matrix2d A = e.A();
  int ink = 0;
  for (int i = 0; i < 16; ++i) {
    const Eigen::Vector2d p = e.centre + 1.5 * (A * rayDir(i, 16));
    ink += sign * (sampleBilinear(grey, p.x(), p.y()) - lv.mid()) > 0;
  }
  if (ink > 6) return {&RejectCounts::gap, "no gap around the dot"};
  return {};
}

RingTargetDetector::Rejection RingTargetDetector::fitDotEdges(const cv::Mat& grey, double sign, bool fast, Levels& lv,
                                                              DotEstimate& dot) {
  constexpr Rejection kNoEdge{&RejectCounts::edge_fit, "no elliptical dot edge"};
  Ellipse& e = dot.ellipse;
  // Without a good guess, a coarse fit (16 rays, samples every 0.5 px) first: it
  // also rejects most non-dots (e.g. code-ring segments) at a sixth of the cost.
  // Tracking (fast, good guess): one fit with 5/8 of the rays.
  if (!fitDot(grey, e, lv.mid(), sign, fast ? std::max(16, options_.edge_rays * 5 / 8) : 16, dot.rms, dot.points,
              fast ? 0.35 : 0.5))
    return kNoEdge;
  if (!fast) {
    lv = measureLevels(grey, e, sign);
    if (lv.contrast < options_.min_contrast) return {&RejectCounts::contrast, "contrast too low"};
    // The coarse fit leaves the edge within a few percent of ρ = 1: edge points
    // farther than 0.35 from it are outliers, and their samples are skipped.
    if (!fitDot(grey, e, lv.mid(), sign, options_.edge_rays, dot.rms, dot.points, 0.35, 0.35)) return kNoEdge;
  }
  if (dot.rms > options_.max_edge_rms_px + 0.03 * e.b) return {&RejectCounts::edge_fit, "dot edge is not an ellipse"};
  return {};
}

RingTargetDetector::Rejection RingTargetDetector::concentricTest(const cv::Mat& grey, const Ellipse& e,
                                                                 const Levels& lv, double sign) const {
  // The gap annulus (r … 2r) is uniform ground; and the dot is filled (a glyph
  // with a hole, e.g. a label's "0", is not a dot).
  const Eigen::Matrix2d A = e.A();
  for (int i = 0; i <= 8; ++i) {
    const Eigen::Vector2d p = i == 8 ? e.centre : e.centre + 0.5 * (A * rayDir(i, 8));
    if (std::abs(sign * (sampleBilinear(grey, p.x(), p.y()) - lv.dot) / lv.contrast) > 0.35)
      return {&RejectCounts::gap, "the dot is not filled"};
  }
  const int ng = 48;
  for (int i = 0; i < ng; ++i) {
    const Eigen::Vector2d p = e.centre + 1.5 * (A * rayDir(i, ng));
    if (std::abs(sign * (sampleBilinear(grey, p.x(), p.y()) - lv.ground) / lv.contrast) > 0.3)
      return {&RejectCounts::gap, "gap around the dot is not uniform"};
  }
  return {};
}

void RingTargetDetector::fitDotGreyLevels(const cv::Mat& grey, const Levels& lv, bool fast, DotEstimate& dot) {
  dot.var = 2.0 * std::max(dot.rms * dot.rms, 1e-6) / dot.points;
  dot.cov = dot.var * Eigen::Matrix2d::Identity();
  dot.fit_fallback = false;
  edge_blur_px_ = kDefaultEdgeBlurPx;
  if (!options_.intensity_fit || fast) return;  // tracking (fast) keeps its 1 ms per frame: edge points only
  const DotFit f = fitDotIntensity(grey, dot.ellipse, lv.ground, lv.dot, dot_pixels_);
  if (!f.ok) {
    dot.fit_fallback = true;
    return;
  }
  edge_blur_px_ = f.blur_px;
  dot.ellipse = f.ellipse;
  dot.cov = f.centre_covariance;
  dot.var = 0.5 * dot.cov.trace();
}

void RingTargetDetector::setDot(const DotEstimate& dot, TargetDetection& d) {
  const Ellipse& e = dot.ellipse;
  d.centre = e.centre;
  d.covariance = dot.cov;
  d.has_ellipse = true;
  d.ellipse_centre = e.centre;
  d.ellipse_covariance = d.covariance;
  d.semi_major = e.a;
  d.semi_minor = e.b;
  d.angle = e.theta;
  d.id = -1;
  d.code = 0;
  d.family = TargetFamily::PlainDot;
}

void RingTargetDetector::setCode(const RingRead& rr, const DotEstimate& dot, TargetDetection& d) {
  d.id = *rr.id;
  d.code = smallestRotation(book_.wordOf(rr.segments), options_.bits);
  d.family = familyOf(options_.scheme);
  if (options_.correct_perspective) {
    Eigen::Matrix2d cov;
    d.centre = perspectiveCentre(dot.ellipse, rr.m0, dot.var, cov);
    d.covariance = cov;
  }
}

RefineResult RingTargetDetector::refine(const cv::Mat& grey, const Ellipse& guess, Polarity polarity, bool fast) {
  constexpr Rejection kBorder{&RejectCounts::border, "target cut by the image border"};
  constexpr Rejection kSize{&RejectCounts::edge_fit, "dot size out of range"};
  RefineResult r;
  r.polarity = polarity;
  const bool coded = options_.decode;
  const double sign = polarity == Polarity::Dark ? -1.0 : 1.0;
  auto inside = [&](const Ellipse& el) {
    double hx, hy;
    halfExtent(el, coded ? 3.65 : 1.8, hx, hy);
    return el.centre.x() - hx >= 1 && el.centre.y() - hy >= 1 && el.centre.x() + hx <= grey.cols - 2 &&
           el.centre.y() + hy <= grey.rows - 2;
  };
  if (!inside(guess)) return rejected(r, kBorder);
  Levels lv = measureLevels(grey, guess, sign);
  if (lv.contrast < options_.min_contrast) return rejected(r, {&RejectCounts::contrast, "contrast too low"});
  if (!fast)
    if (const Rejection no = gapPrecheck(grey, guess, lv, sign)) return rejected(r, no);
  DotEstimate dot;
  dot.ellipse = guess;
  if (const Rejection no = fitDotEdges(grey, sign, fast, lv, dot)) return rejected(r, no);
  const Ellipse& edge = dot.ellipse;
  // A coded dot below the size range goes on through the concentric test: when it
  // passes, it is a dot that stands there (ring_unread), though never a detection.
  const bool too_small = 2 * edge.a < 0.9 * options_.min_dot_diameter_px;
  if ((too_small && !coded) || 2 * edge.a > 1.2 * options_.max_dot_diameter_px) return rejected(r, kSize);
  if (!inside(edge)) return rejected(r, kBorder);
  if (const Rejection no = concentricTest(grey, edge, lv, sign)) return rejected(r, no);
  if (too_small) {
    r.ring_unread = !fast;
    r.dot = edge;
    return rejected(r, kSize);
  }
  fitDotGreyLevels(grey, lv, fast, dot);
  const Ellipse& e = dot.ellipse;
  TargetDetection& d = r.detection;
  setDot(dot, d);
  double margin = 1.0;
  if (coded) {
    RingRead rr;
    if (!readCode(grey, e, lv, sign, fast, rr)) {
      r.ring_unread = true;
      r.dot = e;
      return rejected(r, ringRejection(rr));
    }
    margin = rr.margin;
    setCode(rr, dot, d);
  }
  const double fit_q = std::clamp(1.0 - dot.rms / (options_.max_edge_rms_px + 0.03 * e.b), 0.0, 1.0);
  d.quality = fit_q * std::clamp(margin, 0.0, 1.0);
  if (coded && d.quality < options_.min_quality)
    return rejected(r, {&RejectCounts::ambiguous, "weak fit and code split"});
  r.dot = e;
  r.dot_level = lv.dot;
  r.ground_level = lv.ground;
  r.ok = true;
  rejects_.dot_fit_fallbacks += dot.fit_fallback;
  return r;
}

}  // namespace stewart::vision::targets
