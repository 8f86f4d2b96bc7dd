// The reference rig of [V2] as a test scene: two 2048×1536 cameras, f ≈ 3000 px,
// baseline 800 mm, toed in on the platform 1.5 m away, realistic distortion
// (config/cameras/reference_stereo.yaml); the reference platform
// (config/platforms/reference.yaml, home 520 mm above the base plate); the
// clusters of a target layout (config/targets/*.yaml) placed on the base
// ({bb} = {B}), on the platform ({aa} = {A}) and on the auxiliary tool {ee}.
//
// Detections come from a DetectionSource so that the image-based variant
// (render the pair, run the [V1] detector) can replace projectedCentres().
#pragma once

#include "kinematics/pose.hpp"
#include "vision/stereo/camera_model.hpp"
#include "vision/stereo/target_layout.hpp"

#include <functional>
#include <random>
#include <set>

namespace stewart::vision::test {

struct ReferenceScene {
  StereoRig rig;
  TargetLayout layout;
  Eigen::Isometry3d B_T_cam = Eigen::Isometry3d::Identity();  ///< left camera in {B}
  Eigen::Isometry3d B_T_ee = Eigen::Isometry3d::Identity();   ///< auxiliary tool frame in {B}
  Pose home;

  /// True target centres in the left camera frame for a platform pose (B_T_A).
  struct Target {
    int id;
    Eigen::Vector3d X;
  };
  std::vector<Target> targets(const Pose& platform) const;
  /// True cluster frames in the left camera frame.
  Eigen::Isometry3d cam_T_bb() const;
  Eigen::Isometry3d cam_T_ee() const;
  Eigen::Isometry3d cam_T_aa(const Pose& platform) const;
};

/// The look-at construction of the reference rig (used to write the config file).
StereoRig referenceRigByConstruction(Eigen::Isometry3d* B_T_cam = nullptr);

/// Scene with the committed config files: config/cameras/reference_stereo.yaml and `layout_file`.
ReferenceScene makeReferenceScene(const std::string& layout_file);

/// Produces the two cameras' detections of the scene for a platform pose;
/// `hidden` IDs are not seen by either camera.
using DetectionSource = std::function<void(const ReferenceScene&, const Pose& platform, const std::set<int>& hidden,
                                           std::mt19937& rng, Detections& left, Detections& right)>;

/// Projected true centres plus Gaussian noise of sigma_px per axis (covariance σ²·I).
DetectionSource projectedCentres(double sigma_px);

}  // namespace stewart::vision::test
