// Test helper: random single-target views for the detector's acceptance sweep
// (seeded; rendered at test time through vision/targets/renderer.hpp).
#pragma once

#include "vision/targets/renderer.hpp"

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <cmath>
#include <random>
#include <utility>

namespace stewart::vision::targets::test {

struct ViewSpec {
  int bits = 14;
  int id = 1;
  bool light = true;             ///< light target on dark ground
  double dot_diameter_px = 20;   ///< imaged dot diameter of the untilted view at the target's distance
  double tilt_rad = 0;
  double blur_sigma_px = 1.0;
  double noise_sigma = 2.0;
  double focal_px = 2400;       ///< e.g. an 8 mm lens on 3.45 µm pixels
  std::uint64_t seed = 1;
};

/// One target (dot radius 1 mm) through H on a size×size crop: ground 40 / ink 210 (light) or 215 / 45 (dark),
/// supersampled 8×, then blur and noise (seeded from `seed`).
inline cv::Mat renderCrop(const RingCodebook& book, int id, const Eigen::Matrix3d& H, int size, bool light,
                          double blur_sigma_px, double noise_sigma, std::uint64_t seed) {
  cv::Mat canvas = makeCanvas({size, size}, light ? 40.0 : 215.0);
  paintRingTarget(canvas, ringTarget(book, id, 1.0), H, light ? 210.0 : 45.0, 8);
  FinishOptions fo;
  fo.blur_sigma_px = blur_sigma_px;
  fo.noise_sigma = noise_sigma;
  fo.seed = seed * 7919 + 13;
  return finishImage(canvas, fo);
}

struct View {
  cv::Mat image;
  Eigen::Matrix3d H;             ///< target plane (mm) → image
  Eigen::Vector2d true_centre;   ///< projected circle centre
};

/// Renders one target: dot radius 1 mm, seen by a pinhole camera (focal_px)
/// tilted by tilt_rad about a random in-plane axis, random in-plane rotation,
/// seen off-axis (principal point up to 400 px outside the crop); ground 40 / ink 210 (light) or
/// 215 / 45 (dark), supersampled 8×, then blur and noise.
inline View renderView(const RingCodebook& book, const ViewSpec& s) {
  std::mt19937_64 rng(s.seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const double R = 1.0;
  const double Z = 2.0 * s.focal_px * R / s.dot_diameter_px;
  const int size = static_cast<int>(std::ceil(3.0 * s.dot_diameter_px * 1.35 + 24));
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  K(0, 0) = K(1, 1) = s.focal_px;
  // The principal point lies up to ±400 px away from the image (an off-axis
  // crop of a larger sensor); the target is placed to appear near the crop's centre.
  const double ox = (U(rng) - 0.5) * 800, oy = (U(rng) - 0.5) * 800;
  K(0, 2) = 0.5 * (size - 1) + ox;
  K(1, 2) = 0.5 * (size - 1) + oy;
  const double axis_angle = U(rng) * 2 * M_PI, spin = U(rng) * 2 * M_PI;
  const Eigen::Vector3d axis(std::cos(axis_angle), std::sin(axis_angle), 0.0);
  Eigen::Isometry3d c_T_t = Eigen::Isometry3d::Identity();
  c_T_t.linear() = (Eigen::AngleAxisd(s.tilt_rad, axis) * Eigen::AngleAxisd(spin, Eigen::Vector3d::UnitZ())).matrix();
  c_T_t.translation() =
      Eigen::Vector3d((-ox + (U(rng) - 0.5) * 4.0) * Z / s.focal_px, (-oy + (U(rng) - 0.5) * 4.0) * Z / s.focal_px, Z);
  View v;
  v.H = homographyFromPose(K, c_T_t);
  v.true_centre = projectedCentre(v.H);
  v.image = renderCrop(book, s.id, v.H, size, s.light, s.blur_sigma_px, s.noise_sigma, s.seed);
  return v;
}

/// Three CCTDecode N = 12 targets on light paper (400×200): ID 15 twice (x = 100 and 300) and ID 33 (x = 200).
inline cv::Mat duplicateIdScene() {
  const RingCodebook book(12, RingScheme::CctDecode);
  cv::Mat canvas = makeCanvas({400, 200}, 215.0);
  for (const auto& [id, x] : {std::pair{15, 100.0}, std::pair{15, 300.0}, std::pair{33, 200.0}}) {
    Eigen::Matrix3d H = Eigen::Matrix3d::Identity();
    H(0, 0) = H(1, 1) = 9.0;
    H(0, 2) = x;
    H(1, 2) = 100;
    paintRingTarget(canvas, ringTarget(book, id, 1.0), H, 40.0, 4);
  }
  return finishImage(canvas, {0.8, 2.0, 3});
}

}  // namespace stewart::vision::targets::test
