#include "kinematics/forward_kinematics.hpp"

#include "kinematics/jacobians.hpp"

#include <cmath>
#include <sstream>

namespace stewart {

const char* toString(FkStatus s) {
  switch (s) {
    case FkStatus::Converged: return "converged";
    case FkStatus::NotConverged: return "not converged";
    case FkStatus::Singular: return "singular";
    case FkStatus::Diverged: return "diverged";
    case FkStatus::InvalidInput: return "invalid input";
  }
  return "?";
}

namespace {

double residualInto(const Geometry& g, const LegVector& q, const Pose& x, FkWorkspace& ws,
                    const Mat3& R) {
  computeLegState(g, x, R, ws.legs);
  double worst = 0;
  for (int i = 0; i < kLegs; ++i) {
    ws.f[i] = ws.legs.length[i] - g.legLength(i, q[i]);
    worst = std::max(worst, std::abs(ws.f[i]));
  }
  return worst;
}

}  // namespace

FkResult forwardKinematics(const Geometry& g, const LegVector& q, const Pose& seed,
                           FkWorkspace& ws, const FkOptions& opt) {
  FkResult r;
  if (!q.allFinite()) {
    r.reason = "actuator readings contain NaN or inf";
    return r;
  }
  if (!seed.allFinite()) {
    r.reason = "seed pose contains NaN or inf";
    return r;
  }
  for (int i = 0; i < kLegs; ++i) {
    if (g.legLength(i, q[i]) <= 0) {
      std::ostringstream os;
      os << "leg " << i + 1 << " length S+q(1+k) = " << g.legLength(i, q[i]) << " mm is not positive";
      r.reason = os.str();
      return r;
    }
  }
  const double r_a = g.platformScale();  // ≈ r_a, without the fit
  Pose x = seed;
  Mat3 R = rotationFromEuler(x.angles);
  r.residual = residualInto(g, q, x, ws, R);
  for (;;) {
    if (r.residual <= opt.residual_tolerance) {
      r.status = FkStatus::Converged;
      r.pose = x;
      return r;
    }
    if (r.iterations >= opt.max_iterations) {
      std::ostringstream os;
      os << "Newton-Raphson did not reach " << opt.residual_tolerance << " mm in "
         << opt.max_iterations << " iterations (leg residual " << r.residual
         << " mm); the leg lengths may be unreachable or the seed too far";
      r.status = FkStatus::NotConverged;
      r.reason = os.str();
      return r;
    }
    // Linearise: J_S·Δx = −f; in the dimensionless form of Eq. 9 (left side)
    // J_Sr·[Δt/r_a; Δθ] = −f/r_a.
    jacobianSr(ws.legs, eulerRateToOmega(x.angles), r_a, ws.J);
    ws.lu.compute(ws.J);
    r.rcond = ws.lu.rcond();
    if (!(r.rcond >= opt.min_rcond)) {
      std::ostringstream os;
      os << "Jacobian J_Sr is near-singular (rcond " << r.rcond << " < " << opt.min_rcond
         << ") at t = [" << x.t.transpose() << "] mm: the platform is at or near a singular "
         << "configuration";
      r.status = FkStatus::Singular;
      r.reason = os.str();
      return r;
    }
    const Vec6 y = ws.lu.solve(-ws.f / r_a);
    if (!y.allFinite() || y.norm() * r_a > opt.max_step) {
      r.status = FkStatus::Diverged;
      r.reason = "Newton step is not finite or too large: the leg lengths are probably not reachable";
      return r;
    }
    x.t += r_a * y.head<3>();
    x.angles += y.tail<3>();
    ++r.iterations;
    R = rotationFromEuler(x.angles);
    r.residual = residualInto(g, q, x, ws, R);
    if (!std::isfinite(r.residual)) {
      r.status = FkStatus::Diverged;
      r.reason = "leg residual became non-finite";
      return r;
    }
  }
}

FkResult forwardKinematics(const Geometry& g, const LegVector& q, const Pose& seed,
                           const FkOptions& opt) {
  FkWorkspace ws;
  return forwardKinematics(g, q, seed, ws, opt);
}

}  // namespace stewart
