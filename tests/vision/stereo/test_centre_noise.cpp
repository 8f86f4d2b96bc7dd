// How large is the centre noise σ that the accuracy procedure assumes? This
// renders the centre dot of a reference target as the acceptance asks (8×
// supersampled, Gaussian blur σ 0.8 px, Gaussian noise σ 2 grey levels,
// contrast 180, diameter 19 px = 10 mm at 1.56 m with f = 3000 px) and
// measures the scatter of an efficient estimator (maximum-likelihood fit of the
// blurred-disc edge model) over noise realisations. That scatter is the
// noise-only part of the centre error, a lower bound for any detector; the
// [V1] detector's grey-level dot fit reaches it (tests/vision/targets/test_dot_fit.cpp).
#include <catch2/catch.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>
#include <random>

namespace {

cv::Mat renderDot(double cx, double cy, double radius, double blur, double noise, std::mt19937& rng, int size) {
  constexpr int ss = 8;
  cv::Mat hi(size * ss, size * ss, CV_32F, cv::Scalar(40));
  // Pixel (i, j) covers [i − 0.5, i + 0.5) in OpenCV's convention; sample centres of the sub-pixels.
  for (int y = 0; y < hi.rows; ++y)
    for (int x = 0; x < hi.cols; ++x) {
      const double px = (x + 0.5) / ss - 0.5, py = (y + 0.5) / ss - 0.5;
      if ((px - cx) * (px - cx) + (py - cy) * (py - cy) < radius * radius) hi.at<float>(y, x) = 220;
    }
  cv::Mat blurred, lo;
  cv::GaussianBlur(hi, blurred, cv::Size(0, 0), blur * ss);
  cv::resize(blurred, lo, cv::Size(size, size), 0, 0, cv::INTER_AREA);
  std::normal_distribution<double> n(0, noise);
  cv::Mat out(size, size, CV_8U);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x)
      out.at<unsigned char>(y, x) = cv::saturate_cast<unsigned char>(lo.at<float>(y, x) + n(rng));
  return out;
}

// I(p) = b + a·Φ((R − |p − c|)/s): parameters (cx, cy, R, a, b, s).
Eigen::Vector2d fitDot(const cv::Mat& img, Eigen::Matrix<double, 6, 1> q) {
  auto model = [](const Eigen::Matrix<double, 6, 1>& q, double x, double y) {
    const double d = std::hypot(x - q[0], y - q[1]);
    return q[4] + q[3] * 0.5 * std::erfc(-(q[2] - d) / (std::sqrt(2.0) * q[5]));
  };
  for (int it = 0; it < 15; ++it) {
    Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
    for (int y = 0; y < img.rows; ++y)
      for (int x = 0; x < img.cols; ++x) {
        if (std::hypot(x - q[0], y - q[1]) > q[2] + 4) continue;
        const double r = img.at<unsigned char>(y, x) - model(q, x, y);
        Eigen::Matrix<double, 6, 1> J;
        for (int k = 0; k < 6; ++k) {
          Eigen::Matrix<double, 6, 1> d = q;
          const double h = 1e-6 * std::max(1.0, std::abs(q[k]));
          d[k] += h;
          J[k] = (model(d, x, y) - model(q, x, y)) / h;
        }
        H += J * J.transpose();
        g += J * r;
      }
    const Eigen::Matrix<double, 6, 1> step = H.ldlt().solve(g);
    q += step;
    if (step.head<2>().norm() < 1e-7) break;
  }
  return q.head<2>();
}

}  // namespace

TEST_CASE("centre noise of a rendered reference dot", "[stereo][centre-noise]") {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  for (double diameter : {10.0, 19.0, 30.0}) {
    double s2 = 0;
    const int n = 200, size = static_cast<int>(diameter) + 16;
    for (int k = 0; k < n; ++k) {
      const double cx = size / 2.0 + u(rng), cy = size / 2.0 + u(rng);
      const cv::Mat img = renderDot(cx, cy, diameter / 2, 0.8, 2.0, rng, size);
      Eigen::Matrix<double, 6, 1> q0;
      q0 << size / 2.0, size / 2.0, diameter / 2 + 0.3, 170, 45, 1.0;
      const Eigen::Vector2d c = fitDot(img, q0);
      s2 += (c - Eigen::Vector2d(cx, cy)).squaredNorm();
    }
    std::printf("dot diameter %4.1f px: centre error RMS per axis %.4f px (ML fit of the blurred-disc model, %d renders)\n",
                diameter, std::sqrt(s2 / (2 * n)), n);
    // The accuracy procedure of acceptance item 2 assumes σ = 0.005 px for the
    // reference targets (19 px dots); an efficient estimator must reach it.
    if (diameter == 19.0) CHECK(std::sqrt(s2 / (2 * n)) <= 0.005);
  }
}
