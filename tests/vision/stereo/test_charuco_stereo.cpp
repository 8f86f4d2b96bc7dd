// Stereo calibration on rendered ChArUco views of a known rig (partial views
// included): the recovered R, T must be the rig's.
#include "vision/stereo/stereo_calibration.hpp"

#include <catch2/catch.hpp>

#include <Eigen/Geometry>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <random>

using namespace stewart::vision;

TEST_CASE("ChArUco stereo calibration recovers a known rig", "[stereo][calibration]") {
  const BoardParse bp = parseBoardSpec("charuco:9x7:40:30:DICT_5X5_100");
  REQUIRE(bp.ok);
  const BoardSpec& board = bp.board;
  // Board image: 3 px per mm.
  const double ppm = 3.0;
  cv::Mat board_img;
  cv::aruco::CharucoBoard::create(9, 7, 40.f, 30.f, cv::aruco::getPredefinedDictionary(cv::aruco::DICT_5X5_100))
      ->draw(cv::Size(static_cast<int>(9 * 40 * ppm), static_cast<int>(7 * 40 * ppm)), board_img, 0, 1);
  // Rig: 1280×960, f = 1400 px, baseline 200 mm, right camera toed in by 6°.
  const cv::Size size(1280, 960);
  Eigen::Matrix3d K;
  K << 1400, 0, 640, 0, 1400, 480, 0, 0, 1;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(-0.105, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Vector3d T(-200, 1.5, 10);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  std::normal_distribution<double> noise(0, 2.0);
  std::vector<StereoView> views;
  // Plane coordinates (mm) of board-image pixels: X = (u/ppm, v/ppm, 0).
  Eigen::Matrix3d A = Eigen::Matrix3d::Identity();
  A(0, 0) = A(1, 1) = 1.0 / ppm;
  for (int v = 0; v < 14; ++v) {
    const Eigen::Matrix3d Rb = (Eigen::AngleAxisd(0.5 * u(rng), Eigen::Vector3d::UnitX()) *
                                Eigen::AngleAxisd(0.5 * u(rng), Eigen::Vector3d::UnitY()) *
                                Eigen::AngleAxisd(0.3 * u(rng), Eigen::Vector3d::UnitZ()))
                                   .toRotationMatrix();
    // Views 0–2 push the board partly out of the left image (partial ChArUco views).
    const double shift = v < 3 ? 330.0 : 120.0;
    const Eigen::Vector3d tb(shift * u(rng) - 180, 90 * u(rng) - 140, 1000 + 150 * u(rng));
    StereoView sv;
    sv.left_name = "L" + std::to_string(v);
    sv.right_name = "R" + std::to_string(v);
    for (int cam = 0; cam < 2; ++cam) {
      const Eigen::Matrix3d Rc = cam == 0 ? Rb : Eigen::Matrix3d(R * Rb);
      const Eigen::Vector3d tc = cam == 0 ? tb : Eigen::Vector3d(R * tb + T);
      Eigen::Matrix3d H;
      H << Rc.col(0), Rc.col(1), tc;
      H = K * H * A;
      cv::Mat Hc, img;
      cv::eigen2cv(H, Hc);
      cv::warpPerspective(board_img, img, Hc, size, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(140));
      cv::GaussianBlur(img, img, cv::Size(0, 0), 0.7);
      for (auto it = img.begin<unsigned char>(); it != img.end<unsigned char>(); ++it)
        *it = cv::saturate_cast<unsigned char>(*it + noise(rng));
      (cam == 0 ? sv.left : sv.right) = img;
    }
    views.push_back(sv);
  }
  StereoCalibrationOptions o;
  o.corners.refine_half_window = 5;
  const StereoCalibrationResult r = calibrateStereo(views, board, o);
  REQUIRE(r.ok);
  int partial = 0;
  for (std::size_t v = 0; v < 3; ++v) {
    const BoardDetection d = detectBoard(views[v].left, board);
    partial += d.found && d.corners.size() < board.objectPoints().size();
  }
  std::printf("ChArUco rig: RMS %.3f px, epipolar %.3f px, views %d/%d, baseline %.3f mm (true %.3f), "
              "partial left views %d\n",
              r.rms_px, r.epipolar_px, r.views_used, r.views_used + r.views_rejected, r.rig.baseline(), T.norm(), partial);
  CHECK(partial >= 1);
  CHECK(r.views_used >= 12);
  CHECK(r.rms_px < 0.3);
  CHECK(r.rig.baseline() == Approx(T.norm()).epsilon(0.005));
  std::printf("rotation error %.2e rad, cx/cy left %.2f/%.2f right %.2f/%.2f, fx %.2f/%.2f\n",
              Eigen::AngleAxisd(r.rig.R * R.transpose()).angle(), r.rig.left.cx, r.rig.left.cy, r.rig.right.cx,
              r.rig.right.cy, r.rig.left.fx, r.rig.right.fx);
  // The principal points come out 2–4 px off with 13 views tilted ≤ 29°, and the
  // rotation about y trades against their difference (≈ 1.5 mrad measured).
  CHECK(Eigen::AngleAxisd(r.rig.R * R.transpose()).angle() < 3e-3);
  CHECK(r.rig.left.fx == Approx(1400).epsilon(0.005));
  CHECK(std::abs(r.rig.left.D[0]) < 0.05);
}
