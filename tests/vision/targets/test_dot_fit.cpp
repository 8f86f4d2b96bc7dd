// The grey-level dot fit (vision/targets/dot_fit): centre of a rendered, tilted,
// blurred and noisy dot against the exact centre of its imaged ellipse, from
// perturbed starts; both polarities; refusals.
#include "vision/targets/dot_fit.hpp"
#include "vision/targets/renderer.hpp"

#include <catch2/catch.hpp>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/LU>

#include <cmath>
#include <cstdio>
#include <random>

using namespace stewart::vision::targets;

namespace {

// Centre of the image of the circle of radius r under H (pole of the line at infinity).
Eigen::Vector2d conicCentre(const Eigen::Matrix3d& H, double r) {
  const Eigen::Matrix3d Hi = H.inverse();
  const Eigen::Matrix3d C = Hi.transpose() * Eigen::Vector3d(1, 1, -r * r).asDiagonal() * Hi;
  const Eigen::Vector3d c = C.inverse() * Eigen::Vector3d(0, 0, 1);
  return c.head<2>() / c.z();
}

// A camera (f px) looking at a disc of radius r mm at distance z, tilted about a random axis.
Eigen::Matrix3d tiltedDisc(std::mt19937& rng, double f, double z, double tilt_deg, Eigen::Vector2d at) {
  std::uniform_real_distribution<double> u(0, 2 * M_PI);
  const double a = u(rng);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(tilt_deg * M_PI / 180, Eigen::Vector3d(std::cos(a), std::sin(a), 0)).toRotationMatrix();
  T.translation() = Eigen::Vector3d(0, 0, z);
  Eigen::Matrix3d K;
  K << f, 0, at.x(), 0, f, at.y(), 0, 0, 1;
  return homographyFromPose(K, T);
}

}  // namespace

TEST_CASE("dot fit: centre of tilted, blurred, noisy dots within the noise of the exact ellipse centre", "[targets][dot-fit]") {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.5, 0.5), tilt(0, 60);
  std::vector<DotPixel> work;
  for (const bool light : {true, false}) {
    double s2 = 0, max_err = 0, iterations = 0;
    int n = 0, failed = 0;
    for (int k = 0; k < 60; ++k) {
      const Eigen::Vector2d at(40 + u(rng), 40 + u(rng));
      // 5 mm radius at 1.56 m with f = 3000 px: a 19 px dot, as on the reference rig.
      const Eigen::Matrix3d H = tiltedDisc(rng, 3000, 1560, tilt(rng), at);
      const double ground = light ? 30 : 220, ink = light ? 220 : 30;
      cv::Mat canvas = makeCanvas(cv::Size(80, 80), ground);
      paintDisc(canvas, 5.0, H, ink, 32);
      const cv::Mat img = finishImage(canvas, {0.8, 2.0, static_cast<std::uint64_t>(100 + k)});
      const Eigen::Vector2d truth = conicCentre(H, 5.0);
      // Start: the true ellipse's axes from the conic, centre and axes perturbed as an edge fit would leave them.
      const Eigen::Matrix3d Hi = H.inverse();
      const Eigen::Matrix3d C = Hi.transpose() * Eigen::Vector3d(1, 1, -25).asDiagonal() * Hi;
      Eigen::Matrix2d Q = C.topLeftCorner<2, 2>() / (truth.transpose() * C.topLeftCorner<2, 2>() * truth - C(2, 2));
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(Q);
      Ellipse start;
      start.centre = truth + Eigen::Vector2d(0.3 * u(rng), 0.3 * u(rng));
      start.a = 1.0 / std::sqrt(es.eigenvalues()(0)) + 0.2 * u(rng);
      start.b = 1.0 / std::sqrt(es.eigenvalues()(1)) + 0.2 * u(rng);
      start.theta = std::atan2(es.eigenvectors()(1, 0), es.eigenvectors()(0, 0)) + 0.05 * u(rng);
      const DotFit f = fitDotIntensity(img, start, ground + 3 * u(rng), ink + 3 * u(rng), work);
      if (!f.ok) {
        ++failed;
        continue;
      }
      const double e = (f.ellipse.centre - truth).norm();
      s2 += e * e;
      max_err = std::max(max_err, e);
      iterations += f.iterations;
      ++n;
      CHECK(f.blur_px == Approx(std::sqrt(0.8 * 0.8 + 1.0 / 12)).margin(0.15));  // optics + pixel integration
      CHECK(std::abs(f.contrast - (ink - ground)) < 10);
    }
    const double rms = std::sqrt(s2 / (2 * n));
    std::printf("dot fit, %s dots: %d of 60 converged, centre error RMS per axis %.4f px (max %.4f), %.1f iterations\n",
                light ? "light" : "dark", n, rms, max_err, iterations / n);
    CHECK(failed == 0);
    // The maximum-likelihood bound for this dot is ≈ 0.004 px (test_stereo_centre_noise); the
    // edge-point fit it replaces reached 0.007 px on the reference rig's renders.
    CHECK(rms < 0.0055);
    CHECK(max_err < 0.02);
  }
}

TEST_CASE("dot fit: refuses a flat image and a start far from any dot", "[targets][dot-fit]") {
  std::vector<DotPixel> work;
  Ellipse start;
  start.centre = Eigen::Vector2d(40, 40);
  start.a = start.b = 9.5;
  const cv::Mat flat = finishImage(makeCanvas(cv::Size(80, 80), 30.0), {0.8, 2.0, 3});
  CHECK_FALSE(fitDotIntensity(flat, start, 30, 220, work).ok);
  cv::Mat canvas = makeCanvas(cv::Size(80, 80), 30.0);
  Eigen::Matrix3d H = Eigen::Matrix3d::Identity();
  H(0, 0) = H(1, 1) = 2.0;
  H(0, 2) = H(1, 2) = 40.0;
  paintDisc(canvas, 4.75, H, 220.0, 8);
  const cv::Mat img = finishImage(canvas, {0.8, 2.0, 4});
  CHECK(fitDotIntensity(img, start, 30, 220, work).ok);
  start.centre = Eigen::Vector2d(44, 40);  // 4 px off: the fit would have to move further than it may
  CHECK_FALSE(fitDotIntensity(img, start, 30, 220, work).ok);
}
