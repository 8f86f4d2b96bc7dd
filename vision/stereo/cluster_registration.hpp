// Beyond the paper: each cluster's geometry is surveyed once (its targets'
// coordinates in its own frame, averaged over many frames); every frame then
// registers the visible targets to that survey by weighted least squares
// (Kabsch / Umeyama without scale, then Gauss–Newton with the points' full
// covariances) with outlier rejection, so one hidden or
// bad target degrades the pose a little instead of destroying it.
#pragma once

#include "kinematics/types.hpp"
#include "vision/stereo/target_frames.hpp"
#include "vision/stereo/triangulation.hpp"

#include <Eigen/Geometry>

#include <array>
#include <string>
#include <vector>

namespace stewart::vision {

/// Coordinates of a cluster's targets in the cluster frame (mm).
struct ClusterSurvey {
  ClusterDef def;
  std::vector<Eigen::Vector3d> local;  ///< same order as def.ids
  std::vector<double> std_mm;          ///< per-target scatter over the survey frames (0 for nominal)
  int frames = 0;                      ///< frames averaged (0: nominal from the layout)
};

/// The layout's nominal coordinates as a survey (before a survey was made).
ClusterSurvey nominalSurvey(const ClusterDef& def);

struct SurveyResult {
  bool ok = false;
  std::string reason;
  ClusterSurvey survey;
  int frames_skipped = 0;  ///< frames where a target of the cluster was missing or rejected
};

/// Survey over frames of triangulated points: in each frame where all the
/// cluster's targets were triangulated, the frame is built by the paper's rule
/// (buildClusterFrame) and the targets expressed in it; the coordinates are
/// averaged and re-expressed in the frame the rule builds from the averages.
SurveyResult surveyCluster(const ClusterDef& def, const std::vector<std::vector<TriangulatedPoint>>& frames);

enum class RegistrationStatus : unsigned char {
  Ok = 0,
  TooFewTargets,      ///< fewer than 3 of the cluster's targets triangulated
  Collinear,          ///< the visible targets are (nearly) collinear
  OutlierUnresolved,  ///< a residual stays above the threshold with only 3 targets left
};
const char* toString(RegistrationStatus s);

struct RegistrationOptions {
  /// A target whose registration residual exceeds this (mm) is dropped (the
  /// worst first) and the fit repeated, while more than 3 remain.
  double max_residual_mm = 0.3;
  /// Smallest ratio of the second to the first singular value of the visible
  /// survey points (0: collinear).
  double min_planarity = 0.05;
  /// Gauss–Newton iterations with the points' full covariances after Kabsch
  /// (0: Kabsch with scalar weights only).
  int refine_iterations = 2;
};

struct ClusterPose {
  RegistrationStatus status = RegistrationStatus::TooFewTargets;
  /// Pose of the cluster frame in the measurement (left camera) frame.
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  /// 6×6 covariance of the left perturbation ξ = (ρ, φ) (mm, rad) with
  /// T_true = exp(ξ)·T, from the points' covariances (survey error not included).
  Mat6 covariance = Mat6::Zero();
  int visible = 0, used = 0;
  std::array<int, kMaxClusterTargets> rejected_ids{};  ///< the first `visible − used`
  double rms_mm = 0;  ///< registration residual RMS of the used targets
  bool ok() const { return status == RegistrationStatus::Ok; }
};

/// Registers the survey to the triangulated points of one frame (points of
/// other clusters and rejected points are ignored). No allocation.
ClusterPose registerCluster(const ClusterSurvey& survey, const std::vector<TriangulatedPoint>& points,
                            const RegistrationOptions& o = {});

/// Survey as YAML text (a cluster entry of the layout format, with the
/// measured coordinates), for writing it next to the layout.
std::string surveyToYaml(const ClusterSurvey& s);

}  // namespace stewart::vision
