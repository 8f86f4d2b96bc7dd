#include "kinematics/pose_average.hpp"

#include <catch2/catch.hpp>

#include <random>

using namespace stewart;

TEST_CASE("averaging repeated poses: mean, covariance of the mean, outliers rejected") {
  std::mt19937_64 rng(8);
  std::normal_distribution<double> n(0, 1);
  const Pose truth{Vec3(10, -5, 520), Vec3(0.1, -0.2, M_PI - 1e-4)};  // gamma near the wrap
  std::vector<Pose> m;
  for (int k = 0; k < 200; ++k) {
    Pose p = truth;
    for (int c = 0; c < 3; ++c) p.t[c] += 0.01 * n(rng);
    for (int c = 0; c < 3; ++c) p.angles[c] = wrapAngle(p.angles[c] + 1e-4 * n(rng));
    m.push_back(p);
  }
  m[17].t[0] += 5.0;      // a mis-measured frame
  m[42].angles[1] += 0.1;
  const PoseAverage a = averagePoses(m);
  REQUIRE(a.ok);
  CHECK(a.rejected >= 2);
  CHECK(a.used >= 190);
  CHECK((a.mean.t - truth.t).norm() < 4 * 0.01 / std::sqrt(190.0) * std::sqrt(3.0));
  CHECK(std::abs(wrapAngle(a.mean.angles[2] - truth.angles[2])) < 5e-5);
  CHECK(std::sqrt(a.scatter(0, 0)) == Approx(0.01).epsilon(0.15));
  CHECK(a.covariance(0, 0) == Approx(a.scatter(0, 0) / a.used));
}

TEST_CASE("averaging refuses too few or disagreeing measurements and NaN") {
  std::vector<Pose> two(2);
  CHECK_FALSE(averagePoses(two).ok);
  std::vector<Pose> same(5);
  const PoseAverage a = averagePoses(same);  // perfectly repeatable: no spread, nothing rejected
  REQUIRE(a.ok);
  CHECK(a.rejected == 0);
  same[2].t[1] = std::nan("");
  CHECK_FALSE(averagePoses(same).ok);
  std::vector<Mat6> covs(4, Mat6::Identity());
  CHECK_FALSE(averagePoses(std::vector<Pose>(5), &covs).ok);
  std::vector<Mat6> covs5(5, Mat6::Identity() * 4.0);
  const PoseAverage b = averagePoses(std::vector<Pose>(5), &covs5);
  REQUIRE(b.ok);
  CHECK(b.covariance(0, 0) == Approx(4.0 / 5.0));  // frames' own covariance when larger than the scatter
}
