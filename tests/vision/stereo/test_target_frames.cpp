// Acceptance item 3 of [V2]: the {bb}/{aa}/{ee} constructions of §4 Step 3
// against hand-computed cases.
#include "vision/stereo/target_frames.hpp"
#include "vision/stereo/target_layout.hpp"

#include <catch2/catch.hpp>

#include <Eigen/Geometry>

using namespace stewart::vision;
using Eigen::Vector3d;

namespace {

ClusterDef circleCluster(std::vector<int> ids, int x) {
  ClusterDef d;
  d.name = "bb";
  d.ids = std::move(ids);
  d.origin_id = -1;
  d.x_toward_id = x;
  return d;
}

FrameResult build(const ClusterDef& d, const std::vector<Vector3d>& p, std::vector<int> hidden = {}) {
  std::array<bool, kMaxClusterTargets> present;
  present.fill(true);
  for (int h : hidden) present[static_cast<std::size_t>(d.indexOf(h))] = false;
  return buildClusterFrame(d, p.data(), present.data());
}

}  // namespace

TEST_CASE("{bb}: origin at the circle centre, x toward 56, z normal, y by the right hand", "[stereo][frames]") {
  const ClusterDef bb = circleCluster({53, 54, 55, 56}, 56);
  const Vector3d o(100, 200, 300);
  // Counter-clockwise about +z: 53 at 90°, 54 at 180°, 55 at 270°, 56 at 0°, radius 25 mm.
  const std::vector<Vector3d> p{o + Vector3d(0, 25, 0), o + Vector3d(-25, 0, 0), o + Vector3d(0, -25, 0),
                                o + Vector3d(25, 0, 0)};
  const FrameResult f = build(bb, p);
  REQUIRE(f.ok());
  CHECK((f.T.translation() - o).norm() < 1e-12);
  CHECK((f.T.linear() - Eigen::Matrix3d::Identity()).norm() < 1e-12);
  CHECK(f.circle_radius_mm == Approx(25.0));

  // Listed clockwise instead: z flips, x still toward 56, so y = z × x flips too.
  const ClusterDef cw = circleCluster({56, 55, 54, 53}, 56);
  const FrameResult g = build(cw, {p[3], p[2], p[1], p[0]});
  REQUIRE(g.ok());
  CHECK((g.T.linear() - Eigen::Vector3d(1, -1, -1).asDiagonal().toDenseMatrix()).norm() < 1e-12);
}

TEST_CASE("{aa} in a tilted plane: the frame is the plane's rotation", "[stereo][frames]") {
  const ClusterDef aa = circleCluster({15, 16, 17, 18}, 18);
  // Plane rotated 90° about x (its normal is −y of the world), centre (10, −5, 40).
  const Eigen::Matrix3d Rx = Eigen::AngleAxisd(M_PI / 2, Vector3d::UnitX()).toRotationMatrix();
  const Vector3d c(10, -5, 40);
  std::vector<Vector3d> local{{0, 180, 0}, {-180, 0, 0}, {0, -180, 0}, {180, 0, 0}}, p;
  for (const auto& l : local) p.push_back(c + Rx * l);
  const FrameResult f = build(aa, p);
  REQUIRE(f.ok());
  CHECK((f.T.translation() - c).norm() < 1e-10);
  // By hand: x = (1, 0, 0), z = Rx·ez = (0, −1, 0), y = z × x = (0, 0, 1).
  CHECK((f.T.linear().col(0) - Vector3d(1, 0, 0)).norm() < 1e-12);
  CHECK((f.T.linear().col(1) - Vector3d(0, 0, 1)).norm() < 1e-12);
  CHECK((f.T.linear().col(2) - Vector3d(0, -1, 0)).norm() < 1e-12);
}

TEST_CASE("circle through three points: the circumcentre and least-squares plane of a saddle", "[stereo][frames]") {
  const ClusterDef d = circleCluster({1, 2, 3}, 2);
  // Circumcentre of (0,0,0), (2,0,0), (0,2,0) is (1,1,0), radius √2.
  const FrameResult f = build(d, {{0, 0, 0}, {2, 0, 0}, {0, 2, 0}});
  REQUIRE(f.ok());
  CHECK((f.T.translation() - Vector3d(1, 1, 0)).norm() < 1e-12);
  CHECK(f.circle_radius_mm == Approx(std::sqrt(2.0)));
  // x toward target 2 from (1,1,0): (1,−1,0)/√2; z = +z (counter-clockwise order).
  CHECK((f.T.linear().col(0) - Vector3d(1, -1, 0).normalized()).norm() < 1e-12);
  CHECK((f.T.linear().col(2) - Vector3d(0, 0, 1)).norm() < 1e-12);

  // Targets ±h off the plane alternately: by symmetry the fitted plane is z = 0,
  // the circle centre the origin, and x the projection of 56 = (25, 0, −h).
  const ClusterDef bb = circleCluster({53, 54, 55, 56}, 56);
  const double h = 0.2;
  PlaneFit pf;
  const std::vector<Vector3d> p{{0, 25, h}, {-25, 0, -h}, {0, -25, h}, {25, 0, -h}};
  REQUIRE(fitPlane(p.data(), 4, pf));
  CHECK(pf.rms_mm == Approx(h));
  const FrameResult g = build(bb, p);
  REQUIRE(g.ok());
  CHECK(g.T.translation().norm() < 1e-12);
  CHECK((g.T.linear() - Eigen::Matrix3d::Identity()).norm() < 1e-12);
}

TEST_CASE("{ee}: origin at target 37, x toward 39, z normal to the plane of 36-39", "[stereo][frames]") {
  ClusterDef ee;
  ee.name = "ee";
  ee.ids = {36, 37, 38, 39};
  ee.origin_id = 37;
  ee.x_toward_id = 39;
  // In its own frame: 36 (25, 25), 37 (0, 0), 38 (25, −25), 39 (50, 0); placed by
  // a rotation of 30° about z and a shift.
  const Eigen::Matrix3d Rz = Eigen::AngleAxisd(M_PI / 6, Vector3d::UnitZ()).toRotationMatrix();
  const Vector3d t(402.321, 352.760, 422.012);
  std::vector<Vector3d> p;
  for (const Vector3d& l : std::vector<Vector3d>{{25, 25, 0}, {0, 0, 0}, {25, -25, 0}, {50, 0, 0}}) p.push_back(t + Rz * l);
  const FrameResult f = build(ee, p);
  REQUIRE(f.ok());
  CHECK((f.T.translation() - t).norm() < 1e-10);  // target 37, not the circle centre
  CHECK((f.T.linear().col(0) - Vector3d(std::cos(M_PI / 6), std::sin(M_PI / 6), 0)).norm() < 1e-12);
  CHECK((f.T.linear() - Rz).norm() < 1e-12);
}

TEST_CASE("degenerate clusters give an invalid frame with the reason", "[stereo][frames]") {
  const ClusterDef bb = circleCluster({53, 54, 55, 56}, 56);
  const std::vector<Vector3d> line{{0, 0, 0}, {10, 0, 0}, {20, 0, 0}, {30, 0, 0}};
  CHECK(build(bb, line).status == FrameStatus::Collinear);
  const std::vector<Vector3d> ok{{0, 25, 0}, {-25, 0, 0}, {0, -25, 0}, {25, 0, 0}};
  CHECK(build(bb, ok, {53, 54}).status == FrameStatus::TooFewTargets);
  CHECK(build(bb, ok, {56}).status == FrameStatus::TooFewTargets);  // the x target is needed by the rule
  CHECK(build(bb, ok, {53}).ok());                                  // any 3 others define circle and plane
  ClusterDef ee = bb;
  ee.origin_id = 56;
  CHECK(build(ee, ok).status == FrameStatus::OriginOnXTarget);
  CHECK(std::string(toString(FrameStatus::Collinear)).find("collinear") != std::string::npos);
}
