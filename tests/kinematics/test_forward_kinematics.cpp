#include "kinematics/forward_kinematics.hpp"
#include "kinematics/jacobians.hpp"
#include "test_support.hpp"

#include <catch2/catch.hpp>

using namespace stewart;

TEST_CASE("IK (Eq. 1) of home gives q = 0 for the reference platform") {
  const Geometry g = test::reference();
  const IkResult ik = inverseKinematics(g, g.home);
  REQUIRE(ik.ok);
  CHECK(ik.q.cwiseAbs().maxCoeff() < 1e-5);  // S_i are rounded to 1e-6 mm in the file
  Pose bad = g.home;
  bad.t[1] = std::nan("");
  CHECK_FALSE(inverseKinematics(g, bad).ok);
}

TEST_CASE("FK o IK round trip over 10,000 random workspace poses") {
  const Geometry g = test::reference();
  const auto poses = test::randomPoses(g, 10000, 2024, 60, 12);
  REQUIRE(poses.size() == 10000);
  FkWorkspace ws;
  double worst_mm = 0, worst_rad = 0;
  int worst_it = 0;
  for (const Pose& p : poses) {
    const IkResult ik = inverseKinematics(g, p);
    const FkResult fk = forwardKinematics(g, ik.q, g.home, ws);
    REQUIRE(fk.ok());
    const Vec6 d = poseDifference(fk.pose, p);
    worst_mm = std::max(worst_mm, d.head<3>().cwiseAbs().maxCoeff());
    worst_rad = std::max(worst_rad, d.tail<3>().cwiseAbs().maxCoeff());
    worst_it = std::max(worst_it, fk.iterations);
  }
  INFO("worst " << worst_mm << " mm, " << worst_rad << " rad, " << worst_it << " iterations");
  CHECK(worst_mm <= 1e-9);
  CHECK(worst_rad <= 1e-12);
}

TEST_CASE("FK from home converges in <= 6 iterations for every pose of the default schedule") {
  const Geometry g = test::reference();
  const PoseSet set = gridPoseSet(g, PoseSetSpec{});
  REQUIRE(set.poses.size() == 72);
  int worst = 0;
  for (const Pose& p : set.poses) {
    const FkResult fk = forwardKinematics(g, inverseKinematics(g, p).q, g.home);
    REQUIRE(fk.ok());
    worst = std::max(worst, fk.iterations);
  }
  INFO("worst iteration count " << worst);
  CHECK(worst <= 6);
}

TEST_CASE("FK Jacobian: dX/dq = J_S^-1 matches finite differences of the FK solution") {
  const Geometry g = test::reference();
  for (const Pose& p : test::randomPoses(g, 10, 77)) {
    const LegVector q = inverseKinematics(g, p).q;
    LegState st;
    computeLegState(g, p, rotationFromEuler(p.angles), st);
    Mat6 J;
    jacobianS(st, eulerRateToOmega(p.angles), J);
    const Mat6 dXdq = J.inverse();
    Mat6 fd;
    for (int i = 0; i < kLegs; ++i) {
      const double h = 1e-4;
      LegVector qp = q, qm = q;
      qp[i] += h;
      qm[i] -= h;
      const FkResult a = forwardKinematics(g, qp, p), b = forwardKinematics(g, qm, p);
      REQUIRE(a.ok());
      REQUIRE(b.ok());
      fd.col(i) = poseDifference(a.pose, b.pose) / (2 * h);
    }
    // Compare rows of like units separately (mm/mm and rad/mm).
    CHECK((fd.topRows<3>() - dXdq.topRows<3>()).cwiseAbs().maxCoeff() <=
          1e-6 * dXdq.topRows<3>().cwiseAbs().maxCoeff());
    CHECK((fd.bottomRows<3>() - dXdq.bottomRows<3>()).cwiseAbs().maxCoeff() <=
          1e-6 * dXdq.bottomRows<3>().cwiseAbs().maxCoeff());
  }
}

TEST_CASE("FK reports bad input, unreachable legs and singular configurations") {
  const Geometry g = test::reference();
  LegVector q = LegVector::Zero();
  q[2] = std::nan("");
  FkResult r = forwardKinematics(g, q, g.home);
  CHECK(r.status == FkStatus::InvalidInput);
  CHECK_FALSE(r.reason.empty());

  q = LegVector::Constant(-1000.0);  // negative leg lengths
  r = forwardKinematics(g, q, g.home);
  CHECK(r.status == FkStatus::InvalidInput);

  q = LegVector::Zero();
  q[0] = 900.0;  // one leg far longer than the others can follow
  r = forwardKinematics(g, q, g.home);
  CHECK_FALSE(r.ok());
  CHECK_FALSE(r.reason.empty());

  // Seed in the base plane's singular configuration: every leg horizontal, so
  // the t_z column of J_S vanishes.
  Pose flat = g.home;
  flat.t[2] = g.B[0][2] - g.A[0][2];
  r = forwardKinematics(g, LegVector::Zero(), flat);
  CHECK(r.status == FkStatus::Singular);
  CHECK(r.reason.find("singular") != std::string::npos);
}
