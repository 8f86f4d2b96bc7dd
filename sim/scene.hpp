// The scene of the simulated rig ([E1]) and of the [V2] tests: the stereo pair
// (config/cameras/*.yaml) placed in the base frame {B}, the target clusters of a
// layout (config/targets/*.yaml) on the base ({bb}), the platform ({aa}) and the
// auxiliary tool ({ee}), and the bodies that can hide targets (the platform
// plate and the six legs).
//
// What the daemon is told (the layout's nominal target coordinates, B_T_bb,
// A_T_aa) and where things really are differ only by the effects below, all
// zero by default: target installation errors and offsets of the target
// frames from the kinematic frames. Every transform X_T_Y is the pose of Y in X.
#pragma once

#include "kinematics/geometry.hpp"
#include "kinematics/pose.hpp"
#include "vision/stereo/camera_model.hpp"
#include "vision/stereo/target_layout.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace stewart::sim {

/// Camera looking from C at P (both in {B}); image x to the right, y down, the
/// image's "up" toward +z of {B}. Returns B_T_cam.
Eigen::Isometry3d lookAt(const Eigen::Vector3d& C, const Eigen::Vector3d& P);

/// The reference rig of [V2] by construction: seen from the −y side at 35°
/// elevation, the pair's midpoint 1700 mm from a point 250 mm above the base
/// plate, baseline 800 mm along x, each camera toed in on that point; lens
/// data of 2048×1536 / f ≈ 3000 px cameras. `B_T_cam` (left camera in {B}).
vision::StereoRig referenceRigByConstruction(Eigen::Isometry3d* B_T_cam = nullptr);

/// The auxiliary tool's default pose in {B}: a horizontal bar 350 mm in front
/// of the platform (toward the cameras), 450 mm above the base plate, centred on x.
Eigen::Isometry3d defaultToolPose(const vision::TargetLayout& layout);

/// Effects outside the 42-parameter model that concern the targets (all off by default).
struct SceneEffects {
  double base_target_sigma_mm = 0;      ///< installation error of each {bb} target (σ per axis)
  double platform_target_sigma_mm = 0;  ///< installation error of each {aa} target (σ per axis)
  /// True B_T_bb = layout.B_T_bb · bb_offset, true A_T_aa = layout.A_T_aa · aa_offset.
  Pose bb_offset, aa_offset;  ///< t (mm) and (α, β, γ) (rad)
  std::uint64_t seed = 1;     ///< draws the installation errors
};

struct Scene {
  vision::StereoRig rig;
  vision::TargetLayout layout;  ///< what the daemon is told
  Eigen::Isometry3d B_T_cam = Eigen::Isometry3d::Identity();  ///< left camera in {B}
  Eigen::Isometry3d B_T_ee = Eigen::Isometry3d::Identity();   ///< auxiliary tool frame in {B}
  Pose home;
  Geometry geometry;  ///< true geometry: where the legs are drawn (occlusion)

  /// Occluding bodies: the platform plate (a disc of radius plate_radius_mm whose
  /// top surface is z = 0 of {A}, plate_thickness_mm thick) and the legs
  /// (cylinders of leg_diameter_mm between B_i and the true A_i).
  double plate_radius_mm = 250, plate_thickness_mm = 25, leg_diameter_mm = 50;

  /// Effects (installation errors per target, same order as the layout's ids).
  std::vector<Eigen::Vector3d> bb_error, aa_error;
  Eigen::Isometry3d bb_offset = Eigen::Isometry3d::Identity(), aa_offset = Eigen::Isometry3d::Identity();

  enum class Cluster { bb, ee, aa };
  /// True target centres in the left camera frame for a platform pose (B_T_A).
  struct Target {
    int id;
    Eigen::Vector3d X;
    Cluster cluster = Cluster::bb;
  };
  std::vector<Target> targets(const Pose& platform) const;
  /// True target coordinates in its cluster's frame.
  Eigen::Vector3d trueInCluster(Cluster c, std::size_t k) const;
  /// True cluster frames in the left camera frame.
  Eigen::Isometry3d cam_T_bb() const;
  Eigen::Isometry3d cam_T_ee() const;
  Eigen::Isometry3d cam_T_aa(const Pose& platform) const;
  /// Pose of the right camera's frame relative to the left's (X_right = right_T_left · X_left).
  Eigen::Isometry3d right_T_left() const;

  void applyEffects(const SceneEffects& e);
};

/// Where the scene's parts come from (file paths; the sim takes them from the daemon's config).
struct SceneFiles {
  std::string stereo_calibration, target_layout, platform;
};

struct SceneOptions {
  /// Left camera position and the point it looks at (in {B}); unset (NaN) = the reference construction.
  Eigen::Vector3d camera_position = Eigen::Vector3d::Constant(std::nan(""));
  Eigen::Vector3d camera_look_at = Eigen::Vector3d(0, 0, 250);
  /// Tool pose in {B}; unset = defaultToolPose.
  bool tool_pose_set = false;
  Pose tool_pose;
  double plate_radius_mm = 250, plate_thickness_mm = 25;
};

/// Loads the files; throws ConfigError on malformed files. `truth` (may be
/// null: the nominal platform) places the legs.
Scene makeScene(const SceneFiles& files, const SceneOptions& opt = {}, const Geometry* truth = nullptr);

}  // namespace stewart::sim
