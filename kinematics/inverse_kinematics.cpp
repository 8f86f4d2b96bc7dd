#include "kinematics/inverse_kinematics.hpp"

namespace stewart {

void computeLegState(const Geometry& g, const Pose& pose, const Mat3& R, LegState& out) {
  for (int i = 0; i < kLegs; ++i) {
    out.RA[i] = R * g.A[i];
    const Vec3 leg = pose.t + out.RA[i] - g.B[i];  // Eq. 1
    const double L = leg.norm();
    out.length[i] = L;
    out.s[i] = L > 0 ? Vec3(leg / L) : Vec3::Zero();
  }
}

IkResult inverseKinematics(const Geometry& g, const Pose& pose) {
  IkResult r;
  if (!pose.allFinite()) {
    r.reason = "pose contains NaN or inf";
    return r;
  }
  LegState st;
  computeLegState(g, pose, rotationFromEuler(pose.angles), st);
  for (int i = 0; i < kLegs; ++i) {
    r.length[i] = st.length[i];
    r.q[i] = g.actuatorReading(i, st.length[i]);
  }
  r.ok = true;
  return r;
}

}  // namespace stewart
