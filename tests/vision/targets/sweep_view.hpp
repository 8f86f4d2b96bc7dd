// Test helper for the [V3] viewing-angle sweep: one ring target seen by a
// pinhole camera at a chosen *viewing angle* — the angle between the target
// plane's normal and the line of sight from the camera centre to the target's
// centre, so that an off-axis position adds to the tilt against the optical
// axis — at a chosen off-axis angle (line of sight vs optical axis) and with a
// chosen imaged dot size (major axis of the dot's image, from the exact conic).
#pragma once

#include "random_view.hpp"
#include "vision/targets/renderer.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <cmath>
#include <random>

namespace stewart::vision::targets::test {

struct SweepSpec {
  int id = 1;
  bool light = true;
  double view_rad = 0;           ///< plane normal vs line of sight
  double off_axis_rad = 0;       ///< line of sight vs optical axis
  double dot_major_px = 20;      ///< imaged dot, major axis (diameter)
  double focal_px = 900;
  double blur_sigma_px = 0.6;
  double noise_sigma = 2.0;
  std::uint64_t seed = 1;
};

struct SweepView {
  cv::Mat image;
  Eigen::Matrix3d H;             ///< target plane (mm) → crop pixels
  Eigen::Vector2d true_centre;   ///< projected circle centre
  double dot_major_px = 0;       ///< as rendered
};

/// Semi-axes of the image of the circle of radius rho (plane) through H.
inline Eigen::Vector2d imagedSemiAxes(const Eigen::Matrix3d& H, double rho) {
  const Eigen::Matrix3d Hi = H.inverse();
  Eigen::Matrix3d C = Hi.transpose() * Eigen::Vector3d(1, 1, -rho * rho).asDiagonal() * Hi;
  if (C(0, 0) < 0) C = -C;
  const Eigen::Matrix2d A = C.topLeftCorner<2, 2>();
  const Eigen::Vector2d b = C.topRightCorner<2, 1>();
  const double s = b.dot(A.inverse() * b) - C(2, 2);
  const Eigen::Vector2d l = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(A).eigenvalues();
  return {std::sqrt(s / l(0)), std::sqrt(s / l(1))};  // (semi-major, semi-minor)
}

inline SweepView renderSweepView(const RingCodebook& book, const SweepSpec& s) {
  std::mt19937_64 rng(s.seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const double R = 1.0;  // dot radius, mm
  const double psi = U(rng) * 2 * M_PI, chi = U(rng) * 2 * M_PI, spin = U(rng) * 2 * M_PI;
  const Eigen::Vector3d d(std::sin(s.off_axis_rad) * std::cos(psi), std::sin(s.off_axis_rad) * std::sin(psi),
                          std::cos(s.off_axis_rad));  // line of sight
  Eigen::Vector3d e1 = d.unitOrthogonal(), e2 = d.cross(e1);
  const Eigen::Vector3d e = std::cos(chi) * e1 + std::sin(chi) * e2;
  const Eigen::Vector3d z = std::cos(s.view_rad) * d + std::sin(s.view_rad) * e;  // target z: away from the camera
  Eigen::Vector3d x = z.unitOrthogonal();
  x = Eigen::AngleAxisd(spin, z) * x;
  Eigen::Matrix3d Rm;
  Rm.col(0) = x;
  Rm.col(1) = z.cross(x);
  Rm.col(2) = z;
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  K(0, 0) = K(1, 1) = s.focal_px;
  double L = 2.0 * s.focal_px * R / s.dot_major_px;
  Eigen::Matrix3d H;
  double major = 0;
  int size = 0;
  for (int it = 0; it < 3; ++it) {
    Eigen::Isometry3d c_T_t = Eigen::Isometry3d::Identity();
    c_T_t.linear() = Rm;
    c_T_t.translation() = L * d;
    H = homographyFromPose(K, c_T_t);
    major = 2 * imagedSemiAxes(H, R)(0);
    L *= major / s.dot_major_px;
  }
  // Crop around the projected centre (a small window of a larger sensor).
  size = static_cast<int>(std::ceil(3.0 * major * 1.5 + 24));
  const Eigen::Vector2d c = projectedCentre(H);
  const Eigen::Vector2d jitter(U(rng) - 0.5, U(rng) - 0.5);
  Eigen::Matrix3d T = Eigen::Matrix3d::Identity();
  T.topRightCorner<2, 1>() = Eigen::Vector2d(0.5 * (size - 1), 0.5 * (size - 1)) + 2.0 * jitter - c;
  SweepView v;
  v.H = T * H;
  v.true_centre = projectedCentre(v.H);
  v.dot_major_px = major;
  v.image = renderCrop(book, s.id, v.H, size, s.light, s.blur_sigma_px, s.noise_sigma, s.seed);
  return v;
}

}  // namespace stewart::vision::targets::test
