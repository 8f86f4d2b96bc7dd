// fitEllipse (Halíř–Flusser, closed-form eigenvector) against OpenCV's own direct least-squares fit
// (cv::fitEllipseDirect, an implementation we did not write) and symmetricEigen2 against Eigen's solver.
#include "vision/targets/ellipse.hpp"

#include <catch2/catch.hpp>
#include <Eigen/Eigenvalues>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>
#include <random>

using namespace stewart::vision::targets;

namespace {

double angleDiffModPi(double a, double b) {
  double d = std::fmod(a - b, M_PI);
  if (d > M_PI / 2) d -= M_PI;
  if (d < -M_PI / 2) d += M_PI;
  return std::abs(d);
}

}  // namespace

TEST_CASE("fitEllipse agrees with cv::fitEllipseDirect on noisy arcs", "[targets][ellipse]") {
  std::mt19937_64 rng(20261223);
  std::uniform_real_distribution<double> U(0, 1);
  std::normal_distribution<double> N(0, 1);
  int compared = 0, close = 0;
  double ss_ours = 0, ss_cv = 0;  // squared centre errors against the truth
  for (int trial = 0; trial < 2000; ++trial) {
    const double a = 3 + 40 * U(rng), b = a * (0.08 + 0.92 * U(rng)), th = M_PI * (2 * U(rng) - 1);
    const double cx = 40 + 200 * U(rng), cy = 40 + 200 * U(rng), noise = 0.3 * U(rng);
    const double arc = trial % 4 == 0 ? M_PI * (0.6 + 0.4 * U(rng)) : 2 * M_PI;  // some partial arcs
    const int n = 16 + static_cast<int>(60 * U(rng));
    std::vector<Eigen::Vector2d> pts;
    std::vector<cv::Point2f> cvpts;  // OpenCV takes float points: both fits get the same ones
    for (int i = 0; i < n; ++i) {
      const double t = arc * i / n;
      const double x = a * std::cos(t), y = b * std::sin(t);
      const Eigen::Vector2d p(cx + std::cos(th) * x - std::sin(th) * y + noise * N(rng),
                              cy + std::sin(th) * x + std::cos(th) * y + noise * N(rng));
      cvpts.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
      pts.emplace_back(cvpts.back().x, cvpts.back().y);
    }
    const EllipseFit f = fitEllipse(pts);
    const cv::RotatedRect r = cv::fitEllipseDirect(cvpts);
    if (!f.ok) continue;
    ++compared;
    const double ra = 0.5 * std::max(r.size.width, r.size.height), rb = 0.5 * std::min(r.size.width, r.size.height);
    // Against the truth, over all trials (partial arcs are ill-conditioned and the two fits part there).
    ss_ours += (f.ellipse.centre - Eigen::Vector2d(cx, cy)).squaredNorm();
    ss_cv += (Eigen::Vector2d(r.center.x, r.center.y) - Eigen::Vector2d(cx, cy)).squaredNorm();
    if (arc < 2 * M_PI || b < 0.25 * a) continue;
    // Well-conditioned (full ellipse, axis ratio ≥ 0.25): the same ellipse, to the float precision of
    // cv::RotatedRect (≈ 3e-5 px at 240 px).
    ++close;
    const double tol = 1e-4 + 2e-5 * a;
    REQUIRE(f.ellipse.centre.x() == Approx(r.center.x).margin(tol));
    REQUIRE(f.ellipse.centre.y() == Approx(r.center.y).margin(tol));
    REQUIRE(f.ellipse.a == Approx(ra).margin(tol));
    REQUIRE(f.ellipse.b == Approx(rb).margin(tol));
    REQUIRE(f.ellipse.a >= f.ellipse.b);
    if (f.ellipse.a > 1.01 * f.ellipse.b) {
      const double cv_major = (r.size.width >= r.size.height ? r.angle : r.angle + 90) * M_PI / 180;
      REQUIRE(angleDiffModPi(f.ellipse.theta, cv_major) < 1e-4);
    }
  }
  CHECK(close >= 1000);
  // Never worse than OpenCV's fit against the truth (measured: 1.3371 against 1.3389 px RMS, mostly the partial arcs).
  std::printf("centre RMS vs truth: ours %.6g px, cv::fitEllipseDirect %.6g px over %d fits (%d compared closely)\n", std::sqrt(ss_ours / compared), std::sqrt(ss_cv / compared), compared, close);
  CHECK(std::sqrt(ss_ours / compared) <= 1.02 * std::sqrt(ss_cv / compared));
  CHECK(compared >= 1980);
}

TEST_CASE("fitEllipse recovers an exact ellipse", "[targets][ellipse]") {
  std::vector<Eigen::Vector2d> pts;
  const double a = 12.5, b = 4.25, th = 0.7;
  for (int i = 0; i < 40; ++i) {
    const double t = 2 * M_PI * i / 40, x = a * std::cos(t), y = b * std::sin(t);
    pts.emplace_back(300 + std::cos(th) * x - std::sin(th) * y, 200 + std::sin(th) * x + std::cos(th) * y);
  }
  const EllipseFit f = fitEllipse(pts);
  REQUIRE(f.ok);
  CHECK(f.ellipse.centre.x() == Approx(300).margin(1e-9));
  CHECK(f.ellipse.centre.y() == Approx(200).margin(1e-9));
  CHECK(f.ellipse.a == Approx(a).margin(1e-9));
  CHECK(f.ellipse.b == Approx(b).margin(1e-9));
  CHECK(angleDiffModPi(f.ellipse.theta, th) < 1e-10);
  CHECK(f.rms_residual < 1e-9);
}

TEST_CASE("fitEllipse refuses collinear points", "[targets][ellipse]") {
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i < 20; ++i) pts.emplace_back(i, 2.0 * i + 1);
  CHECK_FALSE(fitEllipse(pts).ok);
}

TEST_CASE("symmetricEigen2 matches Eigen's solver", "[targets][ellipse]") {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int trial = 0; trial < 5000; ++trial) {
    const double s = std::pow(10.0, 4 * U(rng));
    const double a = s * U(rng), b = s * U(rng) * (trial % 7 == 0 ? 1e-9 : 1), c = s * U(rng);
    Eigen::Matrix2d M;
    M << a, b, b, c;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(M);
    const SymmetricEigen2 r = symmetricEigen2(a, b, c);
    const double scale = std::abs(es.eigenvalues()(0)) + std::abs(es.eigenvalues()(1));
    REQUIRE(r.lo == Approx(es.eigenvalues()(0)).margin(1e-13 * scale));
    REQUIRE(r.hi == Approx(es.eigenvalues()(1)).margin(1e-13 * scale));
    REQUIRE(r.lo <= r.hi);
    // hi's eigenvector at r.angle: M·v = hi·v.
    const Eigen::Vector2d v(std::cos(r.angle), std::sin(r.angle));
    REQUIRE((M * v - r.hi * v).norm() <= 1e-12 * scale);
    REQUIRE(r.angle > -M_PI / 2 - 1e-15);
    REQUIRE(r.angle <= M_PI / 2 + 1e-15);
  }
}
