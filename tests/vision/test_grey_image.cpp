#include "vision/grey_image.hpp"

#include <catch2/catch.hpp>

using stewart::vision::toGrey8;

TEST_CASE("toGrey8 keeps 8-bit grey without copying") {
  cv::Mat m(4, 5, CV_8UC1, cv::Scalar(7));
  const auto r = toGrey8(m);
  REQUIRE(r.ok);
  CHECK(r.grey.data == m.data);
  CHECK_FALSE(r.converted);
}

TEST_CASE("toGrey8 converts colour and 16-bit, refuses what it cannot read") {
  cv::Mat bgr(3, 3, CV_8UC3, cv::Scalar(10, 20, 30));
  auto r = toGrey8(bgr);
  REQUIRE(r.ok);
  CHECK(r.grey.type() == CV_8UC1);
  CHECK(r.converted);

  cv::Mat g16(3, 3, CV_16UC1, cv::Scalar(256 * 100));
  r = toGrey8(g16);
  REQUIRE(r.ok);
  CHECK(r.grey.at<uchar>(1, 1) == 100);
  CHECK_FALSE(toGrey8(g16, false).ok);

  CHECK_FALSE(toGrey8(cv::Mat()).ok);
  cv::Mat f32(3, 3, CV_32FC1, cv::Scalar(0.5));
  r = toGrey8(f32);
  CHECK_FALSE(r.ok);
  CHECK(r.reason.find("unsupported") != std::string::npos);
  CHECK_FALSE(stewart::vision::readGrey8("/nonexistent/file.png").ok);
}
