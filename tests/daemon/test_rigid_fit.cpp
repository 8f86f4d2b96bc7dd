// daemon/rigid_fit: recovers a known transform; covariance scales with the noise.
#include "daemon/rigid_fit.hpp"

#include <catch2/catch.hpp>

#include <random>

using namespace stewart;
using namespace stewart::daemon;

TEST_CASE("rigid fit recovers bb_T_aa and a covariance consistent with the noise", "[daemon][fit]") {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-150, 150);
  std::normal_distribution<double> noise(0, 0.02);
  Pose truth;
  truth.t = Vec3(12, -7, 530);
  truth.angles = Vec3(deg2rad(3), deg2rad(-2), deg2rad(25));
  const Eigen::Isometry3d T = toIsometry(truth);
  std::vector<Vec3> a(16), b(16);
  for (int i = 0; i < 16; ++i) {
    a[static_cast<std::size_t>(i)] = Vec3(u(rng), u(rng), 0.2 * u(rng));
    b[static_cast<std::size_t>(i)] = T * a[static_cast<std::size_t>(i)] + Vec3(noise(rng), noise(rng), noise(rng));
  }
  const RigidFitResult r = rigidFit(a.data(), b.data(), 16, 1e-6);
  REQUIRE(r.ok);
  Pose p;
  REQUIRE(poseFromIsometry(r.bb_T_aa, p).ok);
  const Vec6 d = poseDifference(p, truth);
  CHECK(d.head<3>().norm() < 0.05);
  CHECK(d.tail<3>().norm() < deg2rad(0.02));
  CHECK(r.rms_mm == Approx(0.02 * std::sqrt(3.0)).epsilon(0.5));
  // σ_x of the position ≈ σ / √n
  CHECK(std::sqrt(r.covariance(0, 0)) == Approx(0.02 / 4.0).epsilon(0.6));
  CHECK((r.covariance - r.covariance.transpose()).norm() < 1e-12);
}

TEST_CASE("collinear points are refused", "[daemon][fit]") {
  std::vector<Vec3> a = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0), Vec3(3, 0, 0)};
  CHECK_FALSE(rigidFit(a.data(), a.data(), 4, 0.01).ok);
  CHECK_FALSE(rigidFit(a.data(), a.data(), 2, 0.01).ok);
}
