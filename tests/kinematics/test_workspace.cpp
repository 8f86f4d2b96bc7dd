#include "kinematics/workspace.hpp"
#include "test_support.hpp"

#include <catch2/catch.hpp>

using namespace stewart;

TEST_CASE("segment distance") {
  CHECK(segmentDistance(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(1, 1, 0)) == Approx(1.0));
  CHECK(segmentDistance(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0.5, -1, 1), Vec3(0.5, 1, 1)) == Approx(1.0));
  CHECK(segmentDistance(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0), Vec3(3, 0, 0)) == Approx(1.0));
  CHECK(segmentDistance(Vec3(0, 0, 0), Vec3(0, 0, 0), Vec3(0, 3, 4), Vec3(0, 3, 4)) == Approx(5.0));
}

TEST_CASE("the paper's repeatability pose is inside the reference workspace") {
  const Geometry g = test::reference();
  const Pose p{g.home.t + Vec3(62, 57, -6), Vec3(-14, 12, 1) * (M_PI / 180.0)};
  const WorkspaceCheck c = checkWorkspace(g, p);
  INFO(describe(g, c));
  CHECK(c.ok());
  CHECK(checkWorkspace(g, g.home).ok());
}

TEST_CASE("each Masory-Wang constraint is detected and described") {
  const Geometry g = test::reference();
  Pose p = g.home;
  p.t[2] += 200;  // beyond +150 mm stroke
  WorkspaceCheck c = checkWorkspace(g, p);
  CHECK((c.violations & kWsStroke));
  CHECK(describe(g, c).find("stroke") != std::string::npos);

  p = g.home;
  p.angles[0] = 40 * M_PI / 180;  // 40 deg roll: joints leave their 35 deg cones
  c = checkWorkspace(g, p);
  CHECK((c.violations & (kWsBaseJoint | kWsPlatformJoint)));

  Geometry fat = g;
  fat.limits.leg_diameter = 200;  // legs 200 mm thick touch each other at home
  c = checkWorkspace(fat, g.home);
  CHECK((c.violations & kWsLegInterference));
  CHECK(describe(fat, c).find("interfere") != std::string::npos);

  Pose nan = g.home;
  nan.angles[1] = std::nan("");
  CHECK((checkWorkspace(g, nan).violations & kWsInvalid));
}
