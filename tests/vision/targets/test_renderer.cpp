#include "vision/targets/renderer.hpp"

#include <catch2/catch.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>

using namespace stewart::vision::targets;

TEST_CASE("rendered coverage is the exact area and the centroid is the projected centre") {
  const double scale = 7.3;  // px per mm
  Eigen::Matrix3d H = Eigen::Matrix3d::Identity();
  H << scale * std::cos(0.3), -scale * 0.8 * std::sin(0.3), 61.37, scale * std::sin(0.3), scale * 0.8 * std::cos(0.3),
      58.91, 0, 0, 1;
  cv::Mat canvas = makeCanvas({128, 128}, 0.0);
  paintDisc(canvas, 3.0, H, 1.0, 16);
  const cv::Moments m = cv::moments(canvas);
  const double area = M_PI * 9.0 * scale * scale * 0.8;  // affine: |det| of the linear part
  CHECK(m.m00 == Approx(area).epsilon(1e-3));
  CHECK(m.m10 / m.m00 == Approx(61.37).margin(2e-3));
  CHECK(m.m01 / m.m00 == Approx(58.91).margin(2e-3));
}

TEST_CASE("ring targets fill exactly their code's segments") {
  const RingCodebook book(12, RingScheme::Schneider);
  const int id = 40;
  const RingTarget t = ringTarget(book, id, 1.0);
  Eigen::Matrix3d H = Eigen::Matrix3d::Identity();
  H(0, 0) = H(1, 1) = 20;
  H(0, 2) = H(1, 2) = 79.5;
  const cv::Mat img = renderScene({160, 160}, {{t, H}}, defaultShade(Polarity::Dark), {}, 8);
  const Shade sh = defaultShade(Polarity::Dark);
  for (int k = 0; k < 12; ++k) {
    const double a = (k + 0.5) * 2 * M_PI / 12;
    const int u = static_cast<int>(std::lround(79.5 + 50 * std::cos(a))), v = static_cast<int>(std::lround(79.5 + 50 * std::sin(a)));
    const bool filled = (t.segments >> k) & 1u;
    CHECK(std::abs(img.at<unsigned char>(v, u) - (filled ? sh.ink : sh.ground)) < 1.0);
  }
  CHECK(img.at<unsigned char>(80, 80) == static_cast<unsigned char>(sh.ink));     // dot
  CHECK(img.at<unsigned char>(80, 110) == static_cast<unsigned char>(sh.ground)); // gap at 1.5 r
}

TEST_CASE("finishing is seeded: same seed, same image and blur keeps the mean") {
  cv::Mat canvas = makeCanvas({64, 64}, 100.0);
  const cv::Mat a = finishImage(canvas, {1.0, 2.0, 5}), b = finishImage(canvas, {1.0, 2.0, 5}),
                c = finishImage(canvas, {1.0, 2.0, 6});
  CHECK(cv::norm(a, b, cv::NORM_INF) == 0);
  CHECK(cv::norm(a, c, cv::NORM_INF) > 0);
  CHECK(cv::mean(a)[0] == Approx(100.0).margin(0.2));
}
