// J_Sr, J_Pr and the FK Jacobian against finite differences (≤ 1e-6 relative).
#include "kinematics/forward_kinematics.hpp"
#include "kinematics/jacobians.hpp"
#include "test_support.hpp"

#include <catch2/catch.hpp>

using namespace stewart;

namespace {

LegVector legLengths(const Geometry& g, const Pose& p) { return inverseKinematics(g, p).length; }

double relErr(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1e-300, b.cwiseAbs().maxCoeff());
}

}  // namespace

TEST_CASE("J_S is the derivative of the leg lengths w.r.t. [t, alpha, beta, gamma]") {
  const Geometry g = test::reference();
  for (const Pose& p : test::randomPoses(g, 20, 11)) {
    LegState st;
    const Mat3 R = rotationFromEuler(p.angles);
    computeLegState(g, p, R, st);
    Mat6 J;
    jacobianS(st, eulerRateToOmega(p.angles), J);
    Mat6 Jfd;
    for (int k = 0; k < 6; ++k) {
      const double h = k < 3 ? 1e-4 : 1e-7;
      Vec6 x = p.vector();
      x[k] += h;
      const LegVector Lp = legLengths(g, Pose::fromVector(x));
      x[k] -= 2 * h;
      Jfd.col(k) = (Lp - legLengths(g, Pose::fromVector(x))) / (2 * h);
    }
    CHECK(relErr(J, Jfd) < 1e-6);
  }
}

TEST_CASE("J_Sr (Eq. 12) is the derivative of the dimensionless leg lengths w.r.t. [t_r, theta]") {
  const Geometry g = test::reference();
  const double ra = g.r_a();
  for (const Pose& p : test::randomPoses(g, 20, 12)) {
    LegState st;
    computeLegState(g, p, rotationFromEuler(p.angles), st);
    Mat6 J;
    jacobianSr(st, eulerRateToOmega(p.angles), ra, J);
    Mat6 Jfd;
    for (int k = 0; k < 6; ++k) {
      const double h = 1e-7;
      Vec6 x = p.vector();
      x[k] += k < 3 ? h * ra : h;  // t = t_r * r_a
      const LegVector Lp = legLengths(g, Pose::fromVector(x)) / ra;
      x[k] -= k < 3 ? 2 * h * ra : 2 * h;
      Jfd.col(k) = (Lp - legLengths(g, Pose::fromVector(x)) / ra) / (2 * h);
    }
    CHECK(relErr(J, Jfd) < 1e-6);
  }
}

TEST_CASE("J_Pr (Eq. 12): minus the derivative of the loop residual w.r.t. the dimensionless parameters") {
  // f_i = |t + R A_i - B_i| - S_i - q_i; Eq. 9 gives J_Sr dX_r = J_Pr dzeta_r, i.e. J_Pr = -df_r/dzeta_r.
  const Geometry g = test::reference();
  const double ra = g.r_a();
  for (const Pose& p : test::randomPoses(g, 10, 13)) {
    LegState st;
    const Mat3 R = rotationFromEuler(p.angles);
    computeLegState(g, p, R, st);
    Mat6x42 J;
    jacobianPr(st, R, J);
    Mat6x42 Jfd;
    const Vec42 z = g.parameters();
    for (int k = 0; k < kParams; ++k) {
      const double h = 1e-7;
      Vec42 d = Vec42::Zero();
      d[k] = h * ra;
      auto fr = [&](const Geometry& gg) {
        Vec6 f;
        const LegVector L = legLengths(gg, p);
        for (int i = 0; i < 6; ++i) f[i] = (L[i] - gg.S[i]) / ra;
        return f;
      };
      Jfd.col(k) = -(fr(g.withParameters(z + d)) - fr(g.withParameters(z - d))) / (2 * h);
    }
    CHECK(relErr(J, Jfd) < 1e-6);
  }
}

TEST_CASE("J_Sr^-1 J_Pr predicts how the FK pose moves with the parameters (Eq. 12)") {
  const Geometry g = test::reference();
  const double ra = g.r_a();
  const Vec42 z = g.parameters();
  for (const Pose& p : test::randomPoses(g, 5, 14)) {
    const LegVector q = inverseKinematics(g, p).q;
    Mat6x42 G;
    REQUIRE(errorModel(g, p, ra, G));
    Mat6x42 Gfd;
    for (int k = 0; k < kParams; ++k) {
      const double h = 1e-6;
      Vec42 d = Vec42::Zero();
      d[k] = h * ra;
      const FkResult a = forwardKinematics(g.withParameters(z + d), q, p);
      const FkResult b = forwardKinematics(g.withParameters(z - d), q, p);
      REQUIRE(a.ok());
      REQUIRE(b.ok());
      Vec6 dx = poseDifference(a.pose, b.pose);
      dx.head<3>() /= ra;  // dX_r = [dt / r_a, dtheta]
      Gfd.col(k) = dx / (2 * h);
    }
    CHECK(relErr(G, Gfd) < 1e-6);
    // Dimensional model: the same with r_a = 1.
    Mat6x42 Gd;
    REQUIRE(errorModel(g, p, 1.0, Gd));
    // Position rows: dt = dt_r * r_a and dzeta = dzeta_r * r_a, so the scales cancel.
    Mat6x42 Gd_from_r = G;
    Gd_from_r.bottomRows<3>() /= ra;  // dtheta / dzeta = (dtheta / dzeta_r) / r_a
    CHECK(relErr(Gd, Gd_from_r) < 1e-9);
  }
}
