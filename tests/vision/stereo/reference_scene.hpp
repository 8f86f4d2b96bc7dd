// The reference rig of [V2] as a test scene: the scene of the simulator
// (sim/scene.hpp — two 2048×1536 cameras, f ≈ 3000 px, baseline 800 mm, toed in
// on the platform 1.5 m away, the distortion of config/cameras/reference_stereo.yaml;
// the reference platform, home 520 mm above the base plate; the clusters of a
// target layout on the base ({bb} = {B}), on the platform ({aa} = {A}) and on
// the auxiliary tool {ee}), built from the committed config files.
//
// Detections come from a DetectionSource so that the image-based variant
// (render the pair, run the [V1] detector) can replace projectedCentres().
#pragma once

#include "kinematics/pose.hpp"
#include "sim/scene.hpp"
#include "vision/stereo/camera_model.hpp"
#include "vision/stereo/target_layout.hpp"

#include <functional>
#include <random>
#include <set>

namespace stewart::vision::test {

using ReferenceScene = sim::Scene;
using sim::referenceRigByConstruction;

/// Scene with the committed config files: config/cameras/reference_stereo.yaml,
/// config/platforms/reference.yaml and config/targets/`layout_file`; the
/// cameras placed by referenceRigByConstruction, the tool by sim::defaultToolPose.
ReferenceScene makeReferenceScene(const std::string& layout_file);

/// The simulated rig's camera placement (config/rig.yaml `sim:`: left camera at (−400, −963.4, 1733.8) looking
/// at (0, −50, 300), 57.5° elevation; tool at (−300, −425, 425)) with the reference layout.
ReferenceScene simPlacementScene();

/// One target as camera `cam` (0 left, 1 right) sees it: centre and unit normal in that camera's frame, the
/// projection of the centre and the centre of the dot's imaged ellipse (vision::eccentricityPx), px.
struct TargetView {
  Eigen::Vector3d X, normal;
  Vec2 centre_px, ellipse_px;
};
TargetView viewOf(const ReferenceScene& s, const ReferenceScene::Target& t, const Pose& platform, int cam);

/// Produces the two cameras' detections of the scene for a platform pose;
/// `hidden` IDs are not seen by either camera.
using DetectionSource = std::function<void(const ReferenceScene&, const Pose& platform, const std::set<int>& hidden,
                                           std::mt19937& rng, Detections& left, Detections& right)>;

/// Projected true centres plus Gaussian noise of sigma_px per axis (covariance σ²·I).
DetectionSource projectedCentres(double sigma_px);

}  // namespace stewart::vision::test
