// The AprilTag 36h11 family through vpDetectorAprilTag: IDs and centres on
// rendered tags (OpenCV's aruco DICT_APRILTAG_36h11 bitmaps, warped by a
// perspective homography with 4× supersampling, blur and noise).
#include "vision/targets/apriltag.hpp"
#include "vision/targets/renderer.hpp"

#include <catch2/catch.hpp>
#include <opencv2/aruco.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>
#include <random>

using namespace stewart::vision::targets;

TEST_CASE("AprilTag 36h11 tags decode to their IDs with centres at the projected square centre") {
  const auto dict = cv::aruco::getPredefinedDictionary(cv::aruco::DICT_APRILTAG_36h11);
  AprilTagDetector det;
  std::mt19937 rng(36);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  int n = 0, ok = 0, wrong = 0;
  double se = 0;
  Eigen::Vector2d mean_off = Eigen::Vector2d::Zero();
  for (int trial = 0; trial < 40; ++trial) {
    const int id = static_cast<int>(U(rng) * 587);
    // Tag bitmap: 8×8 cells (black border + 6×6 data) inside a one-cell white margin, 20 px per cell.
    cv::Mat tag;
    cv::aruco::drawMarker(dict, id, 160, tag, 1);
    cv::Mat tex(200, 200, CV_8UC1, cv::Scalar(255));
    tag.copyTo(tex(cv::Rect(20, 20, 160, 160)));
    // Texture pixel (u, v) ↦ tag-plane (u − 99.5, v − 99.5) ↦ image through H (4× output scale).
    const double ss = 4, side = 60 + 60 * U(rng);  // tag 60–120 px wide
    const double tilt = U(rng) * 0.9, spin = U(rng) * 6.283;
    Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
    K(0, 0) = K(1, 1) = 1500;
    K(0, 2) = K(1, 2) = 127.5;
    Eigen::Isometry3d c_T_t = Eigen::Isometry3d::Identity();
    c_T_t.linear() = (Eigen::AngleAxisd(tilt, Eigen::Vector3d(std::cos(spin), std::sin(spin), 0)) *
                      Eigen::AngleAxisd(spin, Eigen::Vector3d::UnitZ())).matrix();
    const double Z = 1500 * 200 / side;  // plane units = texture px
    c_T_t.translation() = Eigen::Vector3d((U(rng) - 0.5) * 0.05 * Z, (U(rng) - 0.5) * 0.05 * Z, Z);
    const Eigen::Matrix3d H = homographyFromPose(K, c_T_t);  // tag plane → output image (256×256)
    Eigen::Matrix3d T = Eigen::Matrix3d::Identity();       // texture → tag plane
    T(0, 2) = T(1, 2) = -99.5;
    Eigen::Matrix3d S = Eigen::Matrix3d::Identity();       // output → supersampled output
    S(0, 0) = S(1, 1) = ss;
    S(0, 2) = S(1, 2) = (ss - 1) / 2;
    const Eigen::Matrix3d M = S * H * T;
    cv::Mat Mcv(3, 3, CV_64F);
    for (int r = 0; r < 3; ++r) for (int c = 0; c < 3; ++c) Mcv.at<double>(r, c) = M(r, c);
    cv::Mat big;
    cv::warpPerspective(tex, big, Mcv, cv::Size(256 * 4, 256 * 4), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
                        cv::Scalar(200));
    cv::Mat small, f;
    cv::resize(big, small, cv::Size(256, 256), 0, 0, cv::INTER_AREA);
    small.convertTo(f, CV_32F);
    const cv::Mat img = finishImage(f, {0.7, 2.0, static_cast<std::uint64_t>(trial) + 1});
    const Eigen::Vector2d truth = projectedCentre(H);
    ++n;
    for (const auto& d : det.detect(img)) {
      CHECK(d.family == stewart::vision::TargetFamily::AprilTag36h11);
      if (d.id == id) { ++ok; se += (d.centre - truth).squaredNorm(); mean_off += d.centre - truth; } else { ++wrong; }
    }
  }
  const double rms = std::sqrt(se / std::max(1, ok));
  std::printf("\n  AprilTag 36h11: %d renders, decoded %d, wrong %d, centre RMS %.4f px, mean offset (%.3f, %.3f) px\n", n, ok, wrong, rms, mean_off.x() / std::max(1, ok), mean_off.y() / std::max(1, ok));
  CHECK(wrong == 0);
  CHECK(ok >= n - 1);
  CHECK(rms < 0.08);
}

TEST_CASE("AprilTag detector refuses unusable input cleanly") {
  AprilTagDetector det;
  CHECK(det.detect(cv::Mat()).empty());
  CHECK(det.detect(cv::Mat(4, 4, CV_8UC1, cv::Scalar(0))).empty());
  CHECK(det.detect(cv::Mat(64, 64, CV_16UC1, cv::Scalar(0))).empty());
  cv::Mat noise(120, 160, CV_8UC1);
  cv::randu(noise, 0, 256);
  CHECK(det.detect(noise).empty());
}
