#include "kinematics/pose.hpp"

#include <catch2/catch.hpp>

#include <random>

using namespace stewart;

namespace {
Mat3 rzryrx(const Vec3& a) {
  return (Eigen::AngleAxisd(a[2], Vec3::UnitZ()) * Eigen::AngleAxisd(a[1], Vec3::UnitY()) *
          Eigen::AngleAxisd(a[0], Vec3::UnitX()))
      .toRotationMatrix();
}
Mat3 skewToVecHelper(const Mat3& W, Vec3& w) {
  w = Vec3(W(2, 1), W(0, 2), W(1, 0));
  return W;
}
}  // namespace

TEST_CASE("Eq. 17: R = Rz(gamma) Ry(beta) Rx(alpha)") {
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int k = 0; k < 200; ++k) {
    const Vec3 a(u(rng), u(rng) / 2.0, u(rng));
    CHECK((rotationFromEuler(a) - rzryrx(a)).cwiseAbs().maxCoeff() < 1e-15);
  }
}

TEST_CASE("Eq. 19 extraction equals the paper's formulas and inverts Eq. 17") {
  std::mt19937_64 rng(19);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 500; ++k) {
    const Vec3 a(u(rng) * 3.1, u(rng) * 1.5, u(rng) * 3.1);
    const Mat3 T = rotationFromEuler(a);
    const EulerResult r = eulerFromRotation(T);
    REQUIRE(r.ok);
    CHECK((r.angles - a).cwiseAbs().maxCoeff() < 1e-12);
    // The literal Eq. 19: beta = asin(-T31), alpha = atan2(T32/cb, T33/cb), gamma = atan2(T21/cb, T11/cb).
    const double b = std::asin(-T(2, 0)), cb = std::cos(b);
    CHECK(r.angles[1] == Approx(b).margin(1e-12));
    CHECK(r.angles[0] == Approx(std::atan2(T(2, 1) / cb, T(2, 2) / cb)).margin(1e-12));
    CHECK(r.angles[2] == Approx(std::atan2(T(1, 0) / cb, T(0, 0) / cb)).margin(1e-12));
  }
}

TEST_CASE("Eq. 19 near its limits: precise up to the gimbal margin, a clear error past it") {
  for (double deg : {80.0, 89.0, 89.9, 89.9, -89.9}) {
    const Vec3 a(0.3, deg * M_PI / 180.0, -0.2);
    const EulerResult r = eulerFromRotation(rotationFromEuler(a));
    REQUIRE(r.ok);
    CHECK(std::abs(r.angles[1] - a[1]) < 1e-12);
    CHECK(std::abs(r.angles[0] - a[0]) < 1e-9);
  }
  for (double deg : {90.0, -90.0, 89.99}) {
    const EulerResult r = eulerFromRotation(rotationFromEuler(Vec3(0.1, deg * M_PI / 180.0, 0.2)));
    CHECK_FALSE(r.ok);
    CHECK(r.reason.find("gimbal") != std::string::npos);
  }
  Mat3 bad = Mat3::Identity();
  bad(0, 0) = std::nan("");
  CHECK_FALSE(eulerFromRotation(bad).ok);
}

TEST_CASE("Eq. 5: T_omega maps Euler rates to the angular velocity of R") {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 100; ++k) {
    const Vec3 a(u(rng) * 3, u(rng) * 1.4, u(rng) * 3), rate(u(rng), u(rng), u(rng));
    const double h = 1e-6;
    const Mat3 Rdot = (rotationFromEuler(a + h * rate) - rotationFromEuler(a - h * rate)) / (2 * h);
    Vec3 w;
    skewToVecHelper(Rdot * rotationFromEuler(a).transpose(), w);  // [w]x = Rdot R^T
    const Vec3 expected = eulerRateToOmega(a) * rate;
    CHECK((w - expected).norm() <= 1e-6 * std::max(1.0, expected.norm()));
  }
}

TEST_CASE("pose differences wrap angles") {
  Pose a, b;
  a.angles = Vec3(M_PI - 0.01, 0, 0);
  b.angles = Vec3(-M_PI + 0.01, 0, 0);
  CHECK(poseDifference(a, b)[3] == Approx(-0.02).margin(1e-12));
  CHECK(wrapAngle(3 * M_PI) == Approx(M_PI));
}
