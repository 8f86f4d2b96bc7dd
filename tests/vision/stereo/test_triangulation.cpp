// Triangulation: exactness, covariance against Monte Carlo, rejections.
#include "reference_scene.hpp"

#include "vision/stereo/triangulation.hpp"

#include <catch2/catch.hpp>

using namespace stewart::vision;
using namespace stewart::vision::test;

TEST_CASE("exact projections triangulate exactly and covariance matches the scatter", "[stereo][triangulation]") {
  const ReferenceScene s = makeReferenceScene("reference_layout.yaml");
  const Eigen::Vector3d X = s.targets(s.home)[8].X;  // a platform target
  const Vec2 l = projectPoint(s.rig.left, X), r = projectPoint(s.rig.right, s.rig.R * X + s.rig.T);
  const double sigma = 0.05;
  const Mat2 C = Mat2::Identity() * sigma * sigma;
  const TriangulatedPoint p = triangulatePoint(s.rig, l, C, r, C);
  REQUIRE(p.ok());
  CHECK((p.X - X).norm() < 1e-8);
  CHECK(p.residual_left.norm() < 1e-8);

  std::mt19937 rng(9);
  std::normal_distribution<double> n(0, sigma);
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  const int N = 4000;
  for (int k = 0; k < N; ++k) {
    const TriangulatedPoint q = triangulatePoint(s.rig, l + Vec2(n(rng), n(rng)), C, r + Vec2(n(rng), n(rng)), C);
    S += (q.X - X) * (q.X - X).transpose();
  }
  S /= N;
  // Depth dominates: compare the per-axis variances and the largest eigenvalue (±10 %).
  for (int a = 0; a < 3; ++a) CHECK(S(a, a) == Approx(p.covariance(a, a)).epsilon(0.1));
  CHECK(std::sqrt(S.trace()) == Approx(std::sqrt(p.covariance.trace())).epsilon(0.05));
}

TEST_CASE("one-camera targets, duplicates and mismatches are rejected with a reason", "[stereo][triangulation]") {
  const ReferenceScene s = makeReferenceScene("reference_layout.yaml");
  std::mt19937 rng(1);
  Detections l, r;
  projectedCentres(0.0)(s, s.home, {}, rng, l, r);
  REQUIRE(l.size() == 12);
  r.erase(r.begin());                // first target only in the left image
  l.erase(l.begin() + 1);            // second only in the right image
  r[3].centre.y() += 6.0;            // a mismatch: off its epipolar line by 6 px
  l.push_back(l[5]);                 // a duplicate ID in the left image
  std::vector<TriangulatedPoint> out;
  out.reserve(64);
  triangulate(s.rig, l, r, {}, out);
  auto status = [&](int id) {
    for (const auto& p : out)
      if (p.id == id) return p.status;
    FAIL("id " << id << " missing");
    return PointStatus::Ok;
  };
  const auto& all = s.targets(s.home);
  CHECK(status(all[0].id) == PointStatus::LeftOnly);
  CHECK(status(all[1].id) == PointStatus::RightOnly);
  CHECK(status(r[3].id) == PointStatus::ResidualTooLarge);
  CHECK(status(l[5].id) == PointStatus::DuplicateId);
  int ok = 0;
  for (const auto& p : out) ok += p.ok();
  CHECK(ok == 8);
  CHECK(std::string(toString(PointStatus::LeftOnly)).find("left camera only") != std::string::npos);
  // Garbage centres: never a crash, a reason instead.
  const TriangulatedPoint g = triangulatePoint(s.rig, Vec2(1e9, -1e9), Mat2::Identity(), Vec2(0, 0), Mat2::Identity());
  CHECK_FALSE(g.ok());
}
