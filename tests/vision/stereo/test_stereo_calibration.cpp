// Acceptance item 1 of [V2]: stereo calibration on the 13 real chessboard pairs
// of Debian's opencv-doc (left01 … right14, no 10; 9×6 inner corners). OpenCV
// 4.6's stereo_calib sample reports RMS 0.634 px and "average epipolar err"
// 0.445 px (its figure sums both directions per point) on them.
#include "vision/grey_image.hpp"
#include "vision/stereo/stereo_calibration.hpp"

#include <catch2/catch.hpp>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <filesystem>

using namespace stewart::vision;

namespace {

const char* kData = "/usr/share/doc/opencv-doc/examples/data/";

std::vector<StereoView> loadPairs() {
  std::vector<StereoView> v;
  for (int i = 1; i <= 14; ++i) {
    char l[16], r[16];
    std::snprintf(l, sizeof l, "left%02d.jpg", i);
    std::snprintf(r, sizeof r, "right%02d.jpg", i);
    const std::string lp = std::string(kData) + l, rp = std::string(kData) + r;
    if (!std::filesystem::exists(lp) || !std::filesystem::exists(rp)) continue;
    StereoView s{l, r, readGrey8(lp).grey, readGrey8(rp).grey};
    v.push_back(s);
  }
  return v;
}

BoardSpec board() { return parseBoardSpec("chessboard:9x6:25").board; }

void print(const char* name, const StereoCalibrationResult& r) {
  std::printf("%-44s mono L/R %.3f/%.3f  stereo RMS %.3f px  epipolar %.3f px (sample's figure %.3f)  views %d/%d\n",
              name, r.rms_left_px, r.rms_right_px, r.rms_px, r.epipolar_px, r.epipolar_sample_px, r.views_used,
              r.views_used + r.views_rejected);
}

}  // namespace

TEST_CASE("board specs parse and reject", "[stereo][calibration]") {
  const BoardParse b = parseBoardSpec("chessboard:9x6:25");
  REQUIRE(b.ok);
  CHECK(b.board.cols == 9);
  CHECK(b.board.rows == 6);
  CHECK(b.board.objectPoints().size() == 54);
  CHECK(b.board.objectPoints()[10].x == Approx(25.0));
  CHECK(b.board.objectPoints()[10].y == Approx(25.0));
  CHECK(parseBoardSpec("acircles:4x11:20").ok);
  for (const char* bad : {"chessboard:9x6", "chessboard:9:25", "chessboard:1x6:25", "chessboard:9x6:-1", "hex:9x6:25",
                          "chessboard:9x6:25mm"}) {
    const BoardParse p = parseBoardSpec(bad);
    CHECK_FALSE(p.ok);
    CHECK_FALSE(p.reason.empty());
  }
}

TEST_CASE("bad calibration input: board not found, mismatched sizes, too few views", "[stereo][calibration]") {
  std::vector<StereoView> v = loadPairs();
  if (v.size() < 13) FAIL("opencv-doc examples missing; run scripts/setup");
  v.resize(4);
  cv::Mat blank(480, 640, CV_8UC1, cv::Scalar(128));
  v.push_back({"blank.png", "blank.png", blank, blank});
  cv::Mat small;
  cv::resize(v[0].left, small, cv::Size(320, 240));
  v.push_back({"small.png", v[0].right_name, small, v[0].right});
  cv::Mat small_r;
  cv::resize(v[1].right, small_r, cv::Size(320, 240));
  v.push_back({"small.png", "small_r.png", small, small_r});  // both cameras smaller than the first pair
  const StereoCalibrationResult r = calibrateStereo(v, board());
  REQUIRE(r.ok);
  CHECK(r.views[4].reason.find("not found") != std::string::npos);
  CHECK(r.views[5].reason.find("same resolution") != std::string::npos);
  CHECK(r.views[6].reason.find("differs from the first pair") != std::string::npos);
  CHECK_FALSE(r.views[6].used);
  CHECK_FALSE(r.views[4].used);
  CHECK_FALSE(r.views[5].used);
  CHECK(r.views_rejected >= 3);

  const std::vector<StereoView> two(v.begin(), v.begin() + 2);
  const StereoCalibrationResult f = calibrateStereo(two, board());
  CHECK_FALSE(f.ok);
  CHECK(f.reason.find("at least 3") != std::string::npos);
}

TEST_CASE("stereo calibration variants on the opencv-doc pairs (report)", "[.variants]") {
  const std::vector<StereoView> v = loadPairs();
  struct Variant {
    const char* name;
    StereoCalibrationOptions o;
  };
  std::vector<Variant> variants;
  auto add = [&](const char* n, auto f) {
    StereoCalibrationOptions o;
    f(o);
    variants.push_back({n, o});
  };
  add("sample-like (rational, fix aspect, zero tan)", [](auto& o) {
    o.rational_model = true; o.fix_aspect_ratio = true; o.zero_tangent = true; o.outlier_factor = 1e9; o.corners.refine_half_window = 5;
    o.refine_intrinsics_in_stereo = true; });
  add("5-coef, w5, no rejection, refine", [](auto& o) { o.outlier_factor = 1e9; o.corners.refine_half_window = 5; });
  add("5-coef, w5, no rejection, fixed intr.", [](auto& o) { o.outlier_factor = 1e9; o.refine_intrinsics_in_stereo = false; o.corners.refine_half_window = 5; });
  add("5-coef, rejection, refine", [](auto& o) { o.corners.refine_half_window = 5; });
  add("5-coef, window 3, refine", [](auto& o) { o.corners.refine_half_window = 3; });
  add("5-coef, window 7, refine", [](auto& o) { o.corners.refine_half_window = 7; });
  add("5-coef, SB corners, refine", [](auto& o) { o.corners.sector_based = true; });
  add("5-coef, SB corners, no subpix", [](auto& o) { o.corners.sector_based = true; o.corners.refine_half_window = 0; });
  add("5-coef, window 9, refine", [](auto& o) { o.corners.refine_half_window = 9; });
  add("5-coef, window 11, refine", [](auto& o) { o.corners.refine_half_window = 11; });
  add("default (5-coef, window 7, rejection, refine)", [](auto&) {});
  add("default, fixed intrinsics in stereo", [](auto& o) { o.refine_intrinsics_in_stereo = false; });
  add("default, window 5", [](auto& o) { o.corners.refine_half_window = 5; });
  add("rational, refine", [](auto& o) { o.rational_model = true; });
  add("fix k3, refine", [](auto& o) { o.fix_k3 = true; });
  add("5-coef, fix aspect, refine", [](auto& o) { o.fix_aspect_ratio = true; });
  for (const auto& var : variants) print(var.name, calibrateStereo(v, board(), var.o));

  // OpenCV 4.6's stereo_calib sample itself: no single-camera step, intrinsics
  // from initCameraMatrix2D, 11×11 refinement, its flags.
  std::vector<std::vector<cv::Point2f>> pl, pr;
  CornerOptions co;
  co.refine_half_window = 5;
  for (const auto& s : v) {
    const BoardDetection a = detectBoard(s.left, board(), co), b = detectBoard(s.right, board(), co);
    if (a.found && b.found) pl.push_back(a.corners), pr.push_back(b.corners);
  }
  const std::vector<std::vector<cv::Point3f>> obj(pl.size(), board().objectPoints());
  cv::Mat K1 = cv::initCameraMatrix2D(obj, pl, v[0].left.size(), 0), K2 = cv::initCameraMatrix2D(obj, pr, v[0].left.size(), 0);
  cv::Mat D1, D2, R, T, E, F;
  const double rms = cv::stereoCalibrate(obj, pl, pr, K1, D1, K2, D2, v[0].left.size(), R, T, E, F,
      cv::CALIB_FIX_ASPECT_RATIO | cv::CALIB_ZERO_TANGENT_DIST | cv::CALIB_USE_INTRINSIC_GUESS | cv::CALIB_SAME_FOCAL_LENGTH |
      cv::CALIB_RATIONAL_MODEL | cv::CALIB_FIX_K3 | cv::CALIB_FIX_K4 | cv::CALIB_FIX_K5,
      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-5));
  StereoRig rig;
  rig.left.fx = K1.at<double>(0, 0); rig.left.fy = K1.at<double>(1, 1); rig.left.cx = K1.at<double>(0, 2); rig.left.cy = K1.at<double>(1, 2);
  rig.right.fx = K2.at<double>(0, 0); rig.right.fy = K2.at<double>(1, 1); rig.right.cx = K2.at<double>(0, 2); rig.right.cy = K2.at<double>(1, 2);
  for (int i = 0; i < 8; ++i) rig.left.D[static_cast<std::size_t>(i)] = D1.at<double>(i), rig.right.D[static_cast<std::size_t>(i)] = D2.at<double>(i);
  cv::cv2eigen(R, rig.R);
  rig.T = Eigen::Vector3d(T.at<double>(0), T.at<double>(1), T.at<double>(2));
  const auto epi = epipolarError(rig, pl, pr);
  std::printf("%-44s stereo RMS %.3f px  epipolar %.3f px (sample's figure %.3f)  views %zu\n",
              "OpenCV stereo_calib sample, reproduced", rms, epi.first, epi.second, pl.size());
}

TEST_CASE("acceptance 1: opencv-doc pairs, RMS <= 0.50 px and epipolar <= 0.33 px", "[stereo][calibration]") {
  const std::vector<StereoView> v = loadPairs();
  REQUIRE(v.size() == 13);
  const StereoCalibrationResult r = calibrateStereo(v, board());
  print("default options", r);
  REQUIRE(r.ok);
  CHECK(r.views_used >= 12);
  CHECK(r.rms_px <= 0.50);
  // Both figures: the (mean per direction) and the sample's (sum of
  // both directions per point), each against the 0.33 px bound.
  CHECK(r.epipolar_px <= 0.33);
  CHECK(r.epipolar_sample_px <= 0.33);
  CHECK(r.rig.baseline() > 0);
  CHECK(r.rig.left.width == 640);

  // The written file reads back to the same rig.
  const std::string path = std::filesystem::temp_directory_path() / "stewart_test_stereo.yaml";
  REQUIRE(writeStereoRig(path, r.rig).empty());
  const StereoRig back = readStereoRig(path);
  CHECK(back.left.fx == Approx(r.rig.left.fx));
  CHECK(back.right.D[0] == Approx(r.rig.right.D[0]));
  CHECK((back.R - r.rig.R).norm() < 1e-12);
  CHECK((back.T - r.rig.T).norm() < 1e-9);
  CHECK(back.left.width == 640);
  CHECK(back.rms_px == Approx(r.rms_px));
  std::filesystem::remove(path);
}

TEST_CASE("views without the board: fast rejection, progress per view, a clear message ([R1] defect 6)",
          "[stereo][calibration][bad-input]") {
  // Counting, not timing: the slow full search must not run on an image without chessboard corners
  // (before the fix it ran on every image: > 240 s on 13 noise pairs); the figures are in the README.
  cv::RNG rng(17);
  std::vector<StereoView> noise;
  for (int i = 0; i < 3; ++i) {
    cv::Mat l(480, 640, CV_8UC1), r(480, 640, CV_8UC1);
    rng.fill(l, cv::RNG::UNIFORM, 0, 256);
    rng.fill(r, cv::RNG::UNIFORM, 0, 256);
    noise.push_back({"noise_l" + std::to_string(i), "noise_r" + std::to_string(i), l, r});
  }
  for (const StereoView& v : noise) {
    const BoardDetection d = detectBoard(v.left, board());
    CHECK_FALSE(d.found);
    CHECK_FALSE(d.full_search);
    CHECK(d.reason.find("fast check") != std::string::npos);
  }
  std::vector<std::size_t> progress;
  StereoCalibrationOptions o;
  o.on_view = [&](std::size_t v, std::size_t n, const ViewReport& rep) {
    CHECK(n == noise.size());
    CHECK(rep.left == noise[v].left_name);
    progress.push_back(v);
  };
  const StereoCalibrationResult r = calibrateStereo(noise, board(), o);
  CHECK_FALSE(r.ok);
  CHECK(progress == std::vector<std::size_t>{0, 1, 2});
  CHECK(r.reason.find("found in none of the 3 stereo pair(s)") != std::string::npos);
  CHECK(r.views_rejected == 3);
  for (const ViewReport& v : r.views) CHECK(v.reason.find("left: ") == 0);  // the right image was not searched

  // A real view of the board still gets the full search and is found.
  const std::vector<StereoView> real = loadPairs();
  if (real.empty()) FAIL("opencv-doc examples missing; run scripts/setup");
  const BoardDetection d = detectBoard(real[0].left, board());
  CHECK(d.full_search);
  CHECK(d.found);
}
