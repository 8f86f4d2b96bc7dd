// Sub-pixel dot ellipse from the grey levels themselves: a maximum-likelihood
// (least-squares, Gaussian noise) fit of the blurred-ellipse model to the pixels
// around the dot's edge, started from the edge-point fit of the detector.
//
//   I(p) = I_g + ΔI·Φ(−d(p)/s),  d(p) = (ρ − 1)·ρ / |Qu|,  ρ² = uᵀQu,  u = p − c
//
// with Q = (A·Aᵀ)⁻¹ the ellipse's matrix (3 parameters), c its centre, I_g the
// ground, ΔI the contrast (sign = polarity), s the edge blur (optics, pixel
// integration) and d the signed distance to the ellipse (exact for a circle,
// first order in the eccentricity otherwise). Eight
// parameters, Gauss–Newton with analytic derivatives. Unlike mid-level crossings
// on bilinear samples, no interpolation enters, so the sub-pixel phase of the
// edge does not bias the centre: on the reference rig's renders the edge-point
// fit's centre carried 0.0059 px of fixed error per target, this fit 0.0039 px
// and, once the renderer blurred before pixel integration, ~0.001 px; its noise
// (0.0038 px for a 19 px dot) is the maximum-likelihood bound (README.md). The
// model is centrally symmetric, so what it leaves out (edge curvature under
// blur, pixel integration; both tried, neither moved the centre) changes the
// axes, not the centre.
#pragma once

#include "vision/targets/ellipse.hpp"

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <vector>

namespace stewart::vision::targets {

struct DotFit {
  bool ok = false;
  Ellipse ellipse;
  Eigen::Matrix2d centre_covariance = Eigen::Matrix2d::Identity();  ///< px², from the residuals
  double ground = 0, contrast = 0, blur_px = 0, rms_grey = 0;
  int pixels = 0, iterations = 0;
};

/// A pixel of the fit (coordinates and grey level), kept between calls.
struct DotPixel {
  float x, y, v;
};

/// Refines `start` (edge-point fit; levels `ground`, `dot`) on the pixels within
/// `band_px` of its edge and inside `max_rho` times the ellipse (the code ring
/// starts at 2: where a tilt narrows the gap, its blurred edge would leak into
/// the band, and a coded ring is not symmetric). `pixels`: workspace, reused; no
/// allocation once grown.
/// Stops when the centre moves by less than 1e-4 px. Fails (ok false) when the fit
/// does not converge, moves the centre by more than half a pixel or gives an
/// implausible blur.
DotFit fitDotIntensity(const cv::Mat& grey, const Ellipse& start, double ground, double dot,
                       std::vector<DotPixel>& pixels, double band_px = 3.0, double max_rho = 1.5,
                       int max_iterations = 6);

}  // namespace stewart::vision::targets
