#include "vision/stereo/pose_measurement.hpp"

#include "kinematics/small_math.hpp"

#include "common/yaml_util.hpp"

#include <Eigen/LU>
#include <Eigen/SVD>

#include <algorithm>
#include <sstream>

namespace stewart::vision {

namespace {


// ξ = (ρ, φ) with T = exp(ξ)·T̄ (first order: φ from the rotation vector of R·R̄ᵀ).
Vec6 leftLog(const Eigen::Isometry3d& T, const Eigen::Isometry3d& Tbar) {
  const Eigen::Matrix3d dR = T.linear() * Tbar.linear().transpose();
  const Eigen::AngleAxisd aa(dR);
  Vec6 xi;
  xi.tail<3>() = aa.axis() * aa.angle();
  xi.head<3>() = T.translation() - dR * Tbar.translation();
  return xi;
}

Eigen::Matrix3d projectToRotation(const Eigen::Matrix3d& M) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
  return svd.matrixU() * D * svd.matrixV().transpose();
}

// Adds this frame's reference pose to the running window (or restarts it when
// the pose left the gate) and returns the averaged pose and its covariance.
void averageReference(const PoseMeasurementModel& m, PoseMeasurementData& d, const ClusterPose& ref,
                      Eigen::Isometry3d& T, Mat6& cov, int& frames) {
  const int W = std::clamp(m.reference_window, 1, kMaxReferenceWindow);
  if (W == 1) {
    T = ref.T;
    cov = ref.covariance;
    frames = 1;
    d.window_count = 0;
    return;
  }
  if (d.window_count > 0) {
    Eigen::Isometry3d mean = Eigen::Isometry3d::Identity();
    mean.linear() = projectToRotation(d.window_R_sum);
    mean.translation() = d.window_t_sum / d.window_count;
    const Vec6 xi = leftLog(ref.T, mean);
    const double m2 = xi.dot(ref.covariance.ldlt().solve(xi));
    if (!(m2 <= m.reference_gate)) {
      d.window_count = 0;
      d.window_R_sum.setZero();
      d.window_t_sum.setZero();
      ++d.reference_resets;
    }
  }
  if (d.window_count == W) {  // drop the oldest
    const Eigen::Isometry3d& old = d.window[static_cast<std::size_t>((d.window_head + kMaxReferenceWindow - W) % kMaxReferenceWindow)];
    d.window_R_sum -= old.linear();
    d.window_t_sum -= old.translation();
    --d.window_count;
  }
  d.window[static_cast<std::size_t>(d.window_head)] = ref.T;
  d.window_head = (d.window_head + 1) % kMaxReferenceWindow;
  d.window_R_sum += ref.T.linear();
  d.window_t_sum += ref.T.translation();
  ++d.window_count;
  T.linear() = projectToRotation(d.window_R_sum);
  T.translation() = d.window_t_sum / d.window_count;
  cov = ref.covariance / d.window_count;
  frames = d.window_count;
}

}  // namespace

Mat6 adjoint(const Eigen::Isometry3d& T) {
  Mat6 A = Mat6::Zero();
  const Eigen::Matrix3d R = T.linear();
  A.topLeftCorner<3, 3>() = R;
  A.topRightCorner<3, 3>() = skew(T.translation()) * R;
  A.bottomRightCorner<3, 3>() = R;
  return A;
}

Mat6 poseCovariance(const Eigen::Isometry3d& T, const Mat6& cov_xi) {
  const EulerResult e = eulerFromRotation(T.linear(), 1e-9);
  Mat6 G = Mat6::Zero();
  G.topLeftCorner<3, 3>().setIdentity();
  G.topRightCorner<3, 3>() = -skew(T.translation());
  G.bottomRightCorner<3, 3>() = eulerRateToOmega(e.angles).inverse();
  return G * cov_xi * G.transpose();
}

const char* toString(PoseStatus s) {
  switch (s) {
    case PoseStatus::Ok: return "ok";
    case PoseStatus::NoPlatform: return "platform cluster {aa} not measured";
    case PoseStatus::NoReference: return "reference cluster ({ee}, or {bb} in the direct chain) not measured";
    case PoseStatus::NoBbTee: return "bb_T_ee not measured yet (run the bb_T_ee step first)";
    case PoseStatus::GimbalLock: return "beta within the gimbal-lock limit of Eq. 19";
    case PoseStatus::InvalidImages: return "images are not two 8-bit grey images of the calibrated size";
  }
  return "unknown";
}

BbTee measureBbTee(const ClusterSurvey& bb, const ClusterSurvey& ee,
                   const std::vector<std::vector<TriangulatedPoint>>& frames, const RegistrationOptions& o,
                   int covariance_frames) {
  BbTee r;
  std::vector<Eigen::Isometry3d> Ts;
  for (const auto& f : frames) {
    const ClusterPose b = registerCluster(bb, f, o), e = registerCluster(ee, f, o);
    if (b.ok() && e.ok()) Ts.push_back(b.T.inverse() * e.T);
  }
  r.frames = static_cast<int>(Ts.size());
  if (Ts.empty()) {
    r.reason = "no frame where both {bb} and {ee} registered (" + std::to_string(frames.size()) + " frames)";
    return r;
  }
  Eigen::Matrix3d Rs = Eigen::Matrix3d::Zero();
  Eigen::Vector3d ts = Eigen::Vector3d::Zero();
  for (const auto& T : Ts) Rs += T.linear(), ts += T.translation();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(Rs, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
  r.T.linear() = svd.matrixU() * D * svd.matrixV().transpose();
  r.T.translation() = ts / static_cast<double>(Ts.size());
  Mat6 S = Mat6::Zero();
  for (const auto& T : Ts) {
    const Vec6 xi = leftLog(T, r.T);
    S += xi * xi.transpose();
  }
  const double n = static_cast<double>(Ts.size());
  // The scatter's covariance of the mean, S/(n−1)/n — or of a mean of covariance_frames frames when fewer.
  const double n_mean = covariance_frames > 0 ? std::min(n, static_cast<double>(covariance_frames)) : n;
  r.covariance = n > 1 ? Mat6(S / (n - 1) / n_mean) : Mat6::Zero();
  r.ok = true;
  return r;
}

std::string bbTeeToYaml(const BbTee& b) {
  std::ostringstream os;
  os.precision(17);  // round-trips exactly: a resumed session measures with the very same bb_T_ee
  os << "# bb_T_ee (Eq. 15): pose of {ee} in {bb}, averaged over " << b.frames << " frames.\n";
  os << "# covariance: 6x6 of the mean, left perturbation (rho mm, phi rad), row-major.\n";
  os << "frames: " << b.frames << "\nrotation: [";
  for (int i = 0; i < 9; ++i) os << (i ? ", " : "") << b.T.linear()(i / 3, i % 3);
  os << "]\nt_mm: [" << b.T.translation().x() << ", " << b.T.translation().y() << ", " << b.T.translation().z()
     << "]\ncovariance: [";
  for (int i = 0; i < 36; ++i) os << (i ? ", " : "") << b.covariance(i / 6, i % 6);
  os << "]\n";
  return os.str();
}

BbTee loadBbTee(const std::string& path) {
  const yaml::Ctx top = yaml::loadFile(path);
  BbTee b;
  const auto R = top.child("rotation").numbers(9);
  for (int i = 0; i < 9; ++i) b.T.linear()(i / 3, i % 3) = R[static_cast<std::size_t>(i)];
  if ((b.T.linear().transpose() * b.T.linear() - Eigen::Matrix3d::Identity()).norm() > 1e-6 ||
      b.T.linear().determinant() < 0)
    top.child("rotation").fail("not a rotation matrix — measure bb_T_ee again");
  b.T.translation() = top.child("t_mm").vec3();
  if (top.has("covariance")) {
    const auto C = top.child("covariance").numbers(36);
    for (int i = 0; i < 36; ++i) b.covariance(i / 6, i % 6) = C[static_cast<std::size_t>(i)];
  }
  b.frames = static_cast<int>(top.numberOr("frames", 0));
  b.ok = true;
  yaml::warnKeys(top);
  return b;
}

PoseMeasurementModel nominalPoseModel(const StereoRig& rig, const TargetLayout& layout, const BbTee& bb_T_ee) {
  PoseMeasurementModel m;
  m.rig = rig;
  m.layout = layout;
  m.bb = nominalSurvey(layout.bb);
  m.aa = nominalSurvey(layout.aa);
  m.ee = nominalSurvey(layout.ee);
  m.bb_T_ee = bb_T_ee;
  m.chain = bb_T_ee.ok ? PoseMeasurementModel::Chain::ViaEe : PoseMeasurementModel::Chain::Direct;
  return m;
}

PoseMeasurement measurePose(const PoseMeasurementModel& m, PoseMeasurementData& data, const Detections& left,
                            const Detections& right) {
  return measurePose(m, m.bb_T_ee, m.chain, data, left, right);
}

PoseMeasurement measurePose(const PoseMeasurementModel& m, const BbTee& bb_T_ee, PoseMeasurementModel::Chain chain,
                            PoseMeasurementData& data, const Detections& left, const Detections& right) {
  PoseMeasurement r;
  triangulateTargets(m.rig, m.layout, left, right, m.triangulation, data.eccentricity, data.points);
  r.aa = registerCluster(m.aa, data.points, m.registration);
  if (!r.aa.ok()) {
    r.status = PoseStatus::NoPlatform;
    return r;
  }
  Mat6 cov_bb_aa;
  if (chain == PoseMeasurementModel::Chain::ViaEe) {
    if (!bb_T_ee.ok) {
      r.status = PoseStatus::NoBbTee;
      return r;
    }
    r.ee = registerCluster(m.ee, data.points, m.registration);
    if (!r.ee.ok()) {
      r.status = PoseStatus::NoReference;
      return r;
    }
    // ee_T_aa = (cam_T_ee)⁻¹·cam_T_aa: ξ = Ad(ee_T_cam)·(ξ_aa − ξ_ee).
    Mat6 cov_ref;
    averageReference(m, data, r.ee, r.cam_T_ref, cov_ref, r.reference_frames);
    const Eigen::Isometry3d ee_T_cam = r.cam_T_ref.inverse();
    r.ee_T_aa = ee_T_cam * r.aa.T;
    const Mat6 A = adjoint(ee_T_cam);
    const Mat6 cov_ee_aa = A * (r.aa.covariance + cov_ref) * A.transpose();
    // Eq. 16: bb_T_aa = bb_T_ee · ee_T_aa: ξ = ξ_bbee + Ad(bb_T_ee)·ξ_eeaa.
    r.bb_T_aa = bb_T_ee.T * r.ee_T_aa;
    const Mat6 B = adjoint(bb_T_ee.T);
    cov_bb_aa = bb_T_ee.covariance + B * cov_ee_aa * B.transpose();
  } else {
    r.bb = registerCluster(m.bb, data.points, m.registration);
    if (!r.bb.ok()) {
      r.status = PoseStatus::NoReference;
      return r;
    }
    Mat6 cov_ref;
    averageReference(m, data, r.bb, r.cam_T_ref, cov_ref, r.reference_frames);
    const Eigen::Isometry3d bb_T_cam = r.cam_T_ref.inverse();
    r.bb_T_aa = bb_T_cam * r.aa.T;
    const Mat6 A = adjoint(bb_T_cam);
    cov_bb_aa = A * (r.aa.covariance + cov_ref) * A.transpose();
  }
  // Kinematic frames: B_T_A = B_T_bb · bb_T_aa · (A_T_aa)⁻¹, ξ = Ad(B_T_bb)·ξ_bbaa.
  r.B_T_A = m.layout.B_T_bb * r.bb_T_aa * m.layout.A_T_aa.inverse();
  const Mat6 C = adjoint(m.layout.B_T_bb);
  const Mat6 cov_xi = C * cov_bb_aa * C.transpose();
  const EulerResult e = poseFromIsometry(r.B_T_A, r.pose);
  if (!e.ok) {
    r.status = PoseStatus::GimbalLock;
    return r;
  }
  r.covariance = poseCovariance(r.B_T_A, cov_xi);
  r.status = PoseStatus::Ok;
  return r;
}

}  // namespace stewart::vision
