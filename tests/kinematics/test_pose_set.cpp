#include "kinematics/pose_set.hpp"
#include "test_support.hpp"

#include <catch2/catch.hpp>

using namespace stewart;

TEST_CASE("default Fig. 2 grid: 9 positions x 8 orientations = 72 poses, all in the workspace") {
  const Geometry g = test::reference();
  PoseSetSpec spec;
  CHECK(spec.gridSize() == 72);
  const PoseSet set = measurementPoseSet(g, spec, 72);
  CHECK(set.poses.size() == 72);
  CHECK(set.rejected.empty());
  for (const Pose& p : set.poses) CHECK(checkWorkspace(g, p).ok());
  // Every position node is combined with every orientation node.
  int at_home_position = 0;
  for (const Pose& p : set.poses) at_home_position += (p.t - g.home.t).norm() < 1e-12;
  CHECK(at_home_position == 8);
}

TEST_CASE("other pose counts: Halton poses, uniformly spread, workspace-checked") {
  const Geometry g = test::reference();
  const PoseSet set = measurementPoseSet(g, PoseSetSpec{}, 40);
  REQUIRE(set.poses.size() == 40);
  Vec3 mean = Vec3::Zero();
  for (const Pose& p : set.poses) mean += p.t - g.home.t;
  mean /= 40;
  CHECK(mean.norm() < 10);  // spread about home, not clustered in a corner
}

TEST_CASE("nodes outside the workspace are rejected and listed with their reason") {
  Geometry g = test::reference();
  g.limits.q_min = -10;
  g.limits.q_max = 10;
  const PoseSet set = gridPoseSet(g, PoseSetSpec{});
  CHECK(set.poses.size() + set.rejected.size() == 72);
  REQUIRE_FALSE(set.rejected.empty());
  CHECK(set.rejected.front().reason.find("stroke") != std::string::npos);
}

TEST_CASE("random workspace poses are seeded") {
  const Geometry g = test::reference();
  const auto a = test::randomPoses(g, 20, 5), b = test::randomPoses(g, 20, 5), c = test::randomPoses(g, 20, 6);
  CHECK(a[7].t == b[7].t);
  CHECK(a[7].t != c[7].t);
}
