#include "kinematics/jacobians.hpp"

#include <Eigen/LU>

namespace stewart {

void jacobianS(const LegState& st, const Mat3& T_omega, Mat6& J) { jacobianSr(st, T_omega, 1.0, J); }

void jacobianSr(const LegState& st, const Mat3& T_omega, double r_a, Mat6& J) {
  for (int i = 0; i < kLegs; ++i) {
    J.block<1, 3>(i, 0) = st.s[i].transpose();
    const Vec3 RAr = st.RA[i] / r_a;
    J.block<1, 3>(i, 3) = RAr.cross(st.s[i]).transpose() * T_omega;  // (R·A_ri × s_ri)ᵀ·T_ω
  }
}

void jacobianPr(const LegState& st, const Mat3& R, Mat6x42& J) {
  J.setZero();
  for (int i = 0; i < kLegs; ++i) {
    const int c = kParamsPerLeg * i;
    J.block<1, 3>(i, c) = st.s[i].transpose();                    // ∂/∂B_ri
    J.block<1, 3>(i, c + 3) = -(st.s[i].transpose() * R);         // ∂/∂A_ri
    J(i, c + 6) = 1.0;                                            // ∂/∂S_ri
  }
}

bool linearise(const Geometry& g, const Pose& pose, double r_a, PoseLinearisation& out, double min_rcond) {
  out.R = rotationFromEuler(pose.angles);
  computeLegState(g, pose, out.R, out.st);
  Mat6 J_Sr;
  jacobianSr(out.st, eulerRateToOmega(pose.angles), r_a, J_Sr);
  out.lu.compute(J_Sr);
  out.rcond = out.lu.rcond();
  return out.rcond >= min_rcond;
}

bool errorModel(const Geometry& g, const Pose& pose, double r_a, Mat6x42& G, double min_rcond,
                double* rcond_out) {
  PoseLinearisation lin;
  const bool ok = linearise(g, pose, r_a, lin, min_rcond);
  if (rcond_out) *rcond_out = lin.rcond;
  if (!ok) return false;
  // J_Sr⁻¹·J_Pr: J_Pr is block diagonal (one 1×7 row block per leg), so
  // column block i of the product is (column i of J_Sr⁻¹)·(row block i).
  const LegState& st = lin.st;
  const Mat3& R = lin.R;
  const Mat6 Jinv = lin.lu.inverse();
  for (int i = 0; i < kLegs; ++i) {
    const int c = kParamsPerLeg * i;
    Eigen::Matrix<double, 1, kParamsPerLeg> row;
    row.head<3>() = st.s[i].transpose();
    row.segment<3>(3) = -(st.s[i].transpose() * R);
    row[6] = 1.0;
    G.block<6, kParamsPerLeg>(0, c) = Jinv.col(i) * row;
  }
  return true;
}

}  // namespace stewart
