#include "kinematics/accuracy.hpp"

#include <catch2/catch.hpp>

using namespace stewart;

TEST_CASE("Eq. 20: dP and dPhi") {
  Pose a, b;
  a.t = Vec3(1, 2, 2);
  a.angles = Vec3(0.03, 0.04, 0);
  const PoseError e = poseError(a, b);
  CHECK(e.dP == Approx(3.0));
  CHECK(e.dPhi == Approx(0.05));
}

TEST_CASE("Table 4 statistics and improvement percentages") {
  std::vector<PoseError> before{{2.0, deg2rad(0.2)}, {4.0, deg2rad(0.4)}};
  std::vector<PoseError> after{{0.2, deg2rad(0.02)}, {0.6, deg2rad(0.02)}};
  AccuracyTable t{errorStats(before), errorStats(after)};
  CHECK(t.before.mean_mm == Approx(3.0));
  CHECK(t.before.max_mm == Approx(4.0));
  CHECK(t.after.mean_deg == Approx(0.02));
  CHECK(t.improvement_mean_position_pct() == Approx((3.0 - 0.4) / 3.0 * 100));
  CHECK(t.improvement_max_orientation_pct() == Approx(95.0));
  CHECK(formatTable4(t).find("mean dP") != std::string::npos);
}

TEST_CASE("repeatability: largest deviation from the mean of repeated poses (Table 2)") {
  std::vector<Pose> m(4);
  m[0].t = Vec3(1, 0, 0);
  m[1].t = Vec3(-1, 0, 0);
  m[2].t = Vec3(0, 1, 0);
  m[3].t = Vec3(0, -1, 0);
  m[0].angles = Vec3(M_PI - 0.001, 0, 0);
  m[1].angles = Vec3(-M_PI + 0.001, 0, 0);
  m[2].angles = Vec3(M_PI, 0, 0);
  m[3].angles = Vec3(M_PI, 0, 0);
  const Repeatability r = repeatability(m);
  CHECK(r.mean.t.norm() < 1e-12);
  CHECK(r.max_dP_mm == Approx(1.0));
  CHECK(r.max_dPhi_rad == Approx(0.001).margin(1e-9));  // wrap-around handled
}
