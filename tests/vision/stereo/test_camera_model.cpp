// Camera model and stereo files of vision/stereo/camera_model.hpp.
#include "common/config_error.hpp"
#include "common/yaml_util.hpp"
#include "vision/stereo/camera_model.hpp"

#include <catch2/catch.hpp>

#include <Eigen/Geometry>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <random>

using namespace stewart::vision;

namespace {

CameraIntrinsics camera(bool rational) {
  CameraIntrinsics c;
  c.fx = 3002.5;
  c.fy = 2998.0;
  c.cx = 1031.2;
  c.cy = 761.7;
  c.D = {-0.12, 0.09, 4e-4, -3e-4, -0.02, 0, 0, 0};
  if (rational) c.D = {0.31, -0.42, 4e-4, -3e-4, 0.05, 0.45, -0.36, 0.11};
  c.width = 2048;
  c.height = 1536;
  return c;
}

std::string tmp(const char* name) { return (std::filesystem::temp_directory_path() / name).string(); }

void write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

}  // namespace

TEST_CASE("projection agrees with cv::projectPoints, Jacobian with finite differences", "[stereo][camera]") {
  for (bool rational : {false, true}) {
    const CameraIntrinsics c = camera(rational);
    cv::Mat K, D(1, 8, CV_64F);
    cv::eigen2cv(c.K(), K);
    for (int i = 0; i < 8; ++i) D.at<double>(i) = c.D[static_cast<std::size_t>(i)];
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1, 1);
    for (int k = 0; k < 50; ++k) {
      const Eigen::Vector3d X(350 * u(rng), 260 * u(rng), 1500 + 300 * u(rng));
      Eigen::Matrix<double, 2, 3> J;
      const Vec2 px = projectPoint(c, X, &J);
      std::vector<cv::Point3d> in{{X.x(), X.y(), X.z()}};
      std::vector<cv::Point2d> out;
      cv::projectPoints(in, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, D, out);
      CHECK(std::abs(px.x() - out[0].x) < 1e-9);
      CHECK(std::abs(px.y() - out[0].y) < 1e-9);
      for (int a = 0; a < 3; ++a) {
        Eigen::Vector3d d = Eigen::Vector3d::Zero();
        d[a] = 1e-4;
        const Vec2 num = (projectPoint(c, X + d) - projectPoint(c, X - d)) / 2e-4;
        CHECK((num - J.col(a)).norm() < 1e-6);
      }
      // Undistortion inverts the model.
      Vec2 xy;
      REQUIRE(pixelToNormalised(c, px, xy));
      CHECK((xy - Vec2(X.x() / X.z(), X.y() / X.z())).norm() < 1e-12);
    }
  }
}

TEST_CASE("stereo file round trip and OpenCV stereo_calib's intrinsics/extrinsics", "[stereo][camera]") {
  StereoRig rig;
  rig.left = camera(false);
  rig.right = camera(true);
  rig.R = Eigen::AngleAxisd(-0.52, Eigen::Vector3d::UnitY()).toRotationMatrix();
  rig.T = Eigen::Vector3d(-692.8, 3.1, 400.0);
  const std::string p = tmp("stewart_rig.yaml");
  REQUIRE(writeStereoRig(p, rig).empty());
  const StereoRig b = readStereoRig(p);
  CHECK(b.right.rational());
  CHECK(b.right.D[7] == Approx(0.11));
  CHECK((b.R - rig.R).norm() < 1e-12);
  CHECK(b.baseline() == Approx(rig.baseline()));
  // F: x_rᵀ F x_l = 0 for a projected point.
  const Eigen::Vector3d X(40, -30, 1500);
  Vec2 l = rig.left.K().topLeftCorner<2, 2>() * Vec2(X.x() / X.z(), X.y() / X.z()) + Vec2(rig.left.cx, rig.left.cy);
  const Eigen::Vector3d Xr = rig.R * X + rig.T;
  Vec2 r = rig.right.K().topLeftCorner<2, 2>() * Vec2(Xr.x() / Xr.z(), Xr.y() / Xr.z()) + Vec2(rig.right.cx, rig.right.cy);
  CHECK(std::abs(Eigen::Vector3d(r.x(), r.y(), 1).dot(b.fundamental() * Eigen::Vector3d(l.x(), l.y(), 1))) < 1e-9);

  // The sample's pair of files (M1, D1, M2, D2 / R, T).
  const std::string ip = tmp("stewart_intrinsics.yml"), ep = tmp("stewart_extrinsics.yml");
  {
    cv::FileStorage fi(ip, cv::FileStorage::WRITE), fe(ep, cv::FileStorage::WRITE);
    cv::Mat K1, K2, R, T;
    cv::eigen2cv(rig.left.K(), K1);
    cv::eigen2cv(rig.right.K(), K2);
    cv::eigen2cv(rig.R, R);
    cv::eigen2cv(Eigen::Matrix<double, 3, 1>(rig.T), T);
    cv::Mat D1 = (cv::Mat_<double>(1, 5) << -0.12, 0.09, 4e-4, -3e-4, -0.02);
    cv::Mat D2 = (cv::Mat_<double>(1, 8) << 0.31, -0.42, 4e-4, -3e-4, 0.05, 0.45, -0.36, 0.11);
    fi << "M1" << K1 << "D1" << D1 << "M2" << K2 << "D2" << D2;
    fe << "R" << R << "T" << T;
  }
  const StereoRig s = readStereoRig(ip, ep);
  CHECK(s.left.fx == Approx(3002.5));
  CHECK(s.right.D[5] == Approx(0.45));
  CHECK((s.T - rig.T).norm() < 1e-9);
  CHECK_THROWS_WITH(readStereoRig(ip), Catch::Contains("extrinsics.yml"));
}

TEST_CASE("malformed stereo files: file:line:key messages", "[stereo][camera]") {
  const std::string p = tmp("stewart_bad_rig.yaml");
  StereoRig rig;
  rig.left = camera(false);
  rig.right = camera(false);
  rig.T = Eigen::Vector3d(-800, 0, 0);
  std::string good = stereoRigToYaml(rig);
  // Missing key.
  std::string text = good;
  text.replace(text.find("K_right:"), 8, "K_rite:");
  write(p, text);
  CHECK_THROWS_WITH(readStereoRig(p), Catch::Contains("K_right: missing"));
  // Wrong shape: R as 2x2 (keeps the line number of R).
  text = good;
  const auto at = text.find("\nR: !!opencv-matrix");
  REQUIRE(at != std::string::npos);
  text.replace(text.find("rows: 3", at), 7, "rows: 2");
  text.replace(text.find("cols: 3", at), 7, "cols: 2");
  const auto d0 = text.find("data: [", at);
  text.replace(d0, text.find(']', d0) - d0 + 1, "data: [1., 0., 0., 1.]");
  write(p, text);
  CHECK_THROWS_WITH(readStereoRig(p), Catch::Matches(".*stewart_bad_rig.yaml:[0-9]+: R: has shape 2x2.*"));
  // Not a rotation.
  text = good;
  const auto r0 = text.find("data: [", text.find("\nR: !!opencv-matrix"));
  text.replace(r0, text.find(']', r0) - r0 + 1, "data: [2., 0., 0., 0., 1., 0., 0., 0., 1.]");
  write(p, text);
  CHECK_THROWS_WITH(readStereoRig(p), Catch::Contains("not a rotation matrix"));
  // Not YAML / missing file.
  write(p, "this is : : not [ yaml");
  CHECK_THROWS_AS(readStereoRig(p), stewart::ConfigError);
  CHECK_THROWS_AS(readStereoRig(tmp("does_not_exist.yaml")), stewart::ConfigError);
  // A list at the top (fuzz_config_files finding F3): was cv::Exception "isMap()" out of readStereoRig.
  write(p, "%YAML:1.0\n- q1_mm\n");
  CHECK_THROWS_WITH(readStereoRig(p), Catch::Contains("the top level must be a map"));
  std::filesystem::remove(p);
}

TEST_CASE("stereo file: unknown and duplicate keys are warned with file:line ([R1] item 9)", "[stereo][camera][yaml]") {
  StereoRig rig;
  rig.left = camera(false);
  rig.right = camera(false);
  rig.R = Eigen::AngleAxisd(-0.52, Eigen::Vector3d::UnitY()).toRotationMatrix();
  rig.T = Eigen::Vector3d(-692.8, 3.1, 400.0);
  rig.rms_px = 0.25;
  const std::string text = stereoRigToYaml(rig);
  const std::string p = tmp("stewart_keys_rig.yaml");
  write(p, text);
  {
    stewart::yaml::WarningCollector w;
    readStereoRig(p);
    INFO(w.text());
    CHECK(w.messages().empty());  // what stereo-calibrate writes (E, F, R1 … Q) is clean
  }
  const auto n = static_cast<int>(std::count(text.begin(), text.end(), '\n'));
  write(p, text + "rms_px: 0.5\nbaseline_mm: 800\n");
  stewart::yaml::WarningCollector w;
  const StereoRig b = readStereoRig(p);
  INFO(w.text());
  REQUIRE(w.messages().size() == 2);
  CHECK_THAT(w.messages()[0], Catch::Matches(".*stewart_keys_rig.yaml:" + std::to_string(n + 2) +
                                             ": baseline_mm: unknown key, ignored.*"));
  CHECK_THAT(w.messages()[1], Catch::Matches(".*stewart_keys_rig.yaml:" + std::to_string(n + 1) +
                                             ": rms_px: given twice \\(also at line [0-9]+\\); the one at line [0-9]+ is "
                                             "used.*"));
  CHECK(b.rms_px == Approx(0.25));
}
