// 6-DOF pose of the moving platform from one stereo pair (§4, Eq. 15–19):
// triangulate → register {ee}, {aa} (and {bb}) → ee_T_aa = (cam_T_ee)⁻¹·cam_T_aa
// → bb_T_aa = bb_T_ee · ee_T_aa (Eq. 16, bb_T_ee measured once, Eq. 15)
// → B_T_A = B_T_bb · bb_T_aa · (A_T_aa)⁻¹ → t_m (Eq. 18) and (α_m, β_m, γ_m) (Eq. 19),
// with a 6×6 covariance. Model (constant) and Data (per-call buffers) are kept
// apart; after the first call with a given number of targets nothing is allocated.
#pragma once

#include "kinematics/pose.hpp"
#include "vision/stereo/cluster_registration.hpp"
#include "vision/stereo/eccentricity.hpp"

#include <array>
#include <string>
#include <vector>

namespace stewart::vision {

/// Adjoint of T for left perturbations ξ = (ρ, φ): T·exp(ξ)·T⁻¹ = exp(Ad_T ξ).
Mat6 adjoint(const Eigen::Isometry3d& T);
/// Covariance of (t, α, β, γ) of T (Eq. 18–19) from the covariance of its left
/// perturbation ξ = (ρ, φ): dt = ρ − [t]×φ, d(α, β, γ) = T_ω⁻¹ φ (Eq. 5).
Mat6 poseCovariance(const Eigen::Isometry3d& T, const Mat6& cov_xi);

/// bb_T_ee (Eq. 15), measured once with the platform out of the way.
struct BbTee {
  bool ok = false;
  std::string reason;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  Mat6 covariance = Mat6::Zero();  ///< of the mean, left perturbation ξ = (ρ, φ) in {bb}
  int frames = 0;
};
/// Averages bb_T_ee = (cam_T_bb)⁻¹·cam_T_ee over the frames where both clusters
/// register: chordal mean of the rotations, mean of the translations; the
/// covariance is the scatter of the frames divided by their number.
/// `covariance_frames` > 0: the covariance is that of a mean of at most that many frames; 0: S/(n−1)/n
/// of all n. More frames lower the sensor noise in the estimate, not the detector's bias at the one
/// view a survey has, which every frame shares: bench_bb_t_ee on the simulated rig, against the truth,
/// 3.0 µm from 20 frames (σ 2.0), 2.4–2.8 µm from 400 (σ of the plain mean 0.45).
inline constexpr int kBbTeeCovarianceFrames = 20;
BbTee measureBbTee(const ClusterSurvey& bb, const ClusterSurvey& ee,
                   const std::vector<std::vector<TriangulatedPoint>>& frames, const RegistrationOptions& o = {},
                   int covariance_frames = kBbTeeCovarianceFrames);
std::string bbTeeToYaml(const BbTee& b);
BbTee loadBbTee(const std::string& path);  ///< ConfigError on malformed files

enum class PoseStatus : unsigned char {
  Ok = 0,
  NoPlatform,    ///< {aa} did not register (see aa.status)
  NoReference,   ///< {ee} (or {bb} in the direct chain) did not register
  NoBbTee,       ///< the chain via {ee} needs bb_T_ee, which was not measured
  GimbalLock,    ///< Eq. 19 undefined: |cos β| too small
  InvalidImages, ///< not two 8-bit grey images of the calibrated size (stereo_pose.hpp)
};
const char* toString(PoseStatus s);

struct PoseMeasurementModel {
  StereoRig rig;
  TargetLayout layout;
  ClusterSurvey bb, aa, ee;
  BbTee bb_T_ee;
  TriangulationOptions triangulation;
  RegistrationOptions registration;
  /// The paper's chain through the auxiliary frame {ee} (Eq. 16), or {bb}
  /// directly when it is visible together with {aa}.
  enum class Chain { ViaEe, Direct } chain = Chain::ViaEe;
  /// Beyond the paper: the reference cluster ({ee}, or {bb}) does not move
  /// relative to the cameras while they stand still, so its pose may be averaged
  /// over the last `reference_window` frames (1: per frame, as the paper). A
  /// frame whose reference pose differs from the running mean by more than
  /// `reference_gate` (Mahalanobis distance² of the 6-vector ξ under the frame's
  /// covariance; 27.9 is χ²₆ at 99.999 %) restarts the window: the cameras moved.
  int reference_window = 1;
  double reference_gate = 27.9;
};

/// The model with the layout's nominal cluster geometry (before or without a survey) and
/// `bb_T_ee`: the chain through {ee} when it is known, else {bb} directly.
PoseMeasurementModel nominalPoseModel(const StereoRig& rig, const TargetLayout& layout, const BbTee& bb_T_ee = {});

inline constexpr int kMaxReferenceWindow = 256;

struct PoseMeasurementData {
  std::vector<TriangulatedPoint> points;
  EccentricityWork eccentricity;
  /// Running window of reference poses (see PoseMeasurementModel::reference_window).
  std::array<Eigen::Isometry3d, kMaxReferenceWindow> window;
  Eigen::Matrix3d window_R_sum = Eigen::Matrix3d::Zero();
  Eigen::Vector3d window_t_sum = Eigen::Vector3d::Zero();
  int window_count = 0, window_head = 0;
  long reference_resets = 0;  ///< how often the gate restarted the window
  PoseMeasurementData() { points.reserve(64); }
};

struct PoseMeasurement {
  PoseStatus status = PoseStatus::NoPlatform;
  ClusterPose aa, ee, bb;  ///< cam_T_aa, cam_T_ee, cam_T_bb (bb only in the direct chain)
  /// Reference pose used (cam_T_ee or cam_T_bb; averaged over `reference_frames`).
  Eigen::Isometry3d cam_T_ref = Eigen::Isometry3d::Identity();
  int reference_frames = 1;
  Eigen::Isometry3d ee_T_aa = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d bb_T_aa = Eigen::Isometry3d::Identity();  ///< Eq. 16
  Eigen::Isometry3d B_T_A = Eigen::Isometry3d::Identity();
  Pose pose;                       ///< B_T_A as t_m, (α_m, β_m, γ_m) (Eq. 18–19)
  Mat6 covariance = Mat6::Zero();  ///< of (x, y, z, α, β, γ): mm², rad²
  bool ok() const { return status == PoseStatus::Ok; }
};

/// One stereo pair's detections → pose. `data.points` holds the triangulated targets afterwards.
PoseMeasurement measurePose(const PoseMeasurementModel& m, PoseMeasurementData& data, const Detections& left,
                            const Detections& right);
/// The same with the chain and bb_T_ee given instead of the model's (the "stereo pair → pose"
/// unit keeps a bb_T_ee measured online in its workspace, stereo_pose.hpp).
PoseMeasurement measurePose(const PoseMeasurementModel& m, const BbTee& bb_T_ee, PoseMeasurementModel::Chain chain,
                            PoseMeasurementData& data, const Detections& left, const Detections& right);

}  // namespace stewart::vision
