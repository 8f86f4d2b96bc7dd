#include "reference_scene.hpp"

#include "vision/stereo/eccentricity.hpp"

namespace stewart::vision::test {

ReferenceScene makeReferenceScene(const std::string& layout_file) {
  const std::string cfg = std::string(STEWART_SOURCE_DIR) + "/config/";
  return sim::makeScene({cfg + "cameras/reference_stereo.yaml", cfg + "targets/" + layout_file,
                         cfg + "platforms/reference.yaml"});
}

ReferenceScene simPlacementScene() {
  const std::string cfg = std::string(STEWART_SOURCE_DIR) + "/config/";
  sim::SceneOptions o;
  o.camera_position = Eigen::Vector3d(-400, -963.4, 1733.8);
  o.camera_look_at = Eigen::Vector3d(0, -50, 300);
  o.tool_pose_set = true;
  o.tool_pose.t = Eigen::Vector3d(-300, -425, 425);
  return sim::makeScene(
      {cfg + "cameras/reference_stereo.yaml", cfg + "targets/reference_layout.yaml", cfg + "platforms/reference.yaml"}, o);
}

TargetView viewOf(const ReferenceScene& s, const ReferenceScene::Target& t, const Pose& platform, int cam) {
  const Eigen::Isometry3d T = t.cluster == ReferenceScene::Cluster::bb   ? s.cam_T_bb()
                              : t.cluster == ReferenceScene::Cluster::ee ? s.cam_T_ee()
                                                                         : s.cam_T_aa(platform);
  const Eigen::Isometry3d c_T_left = cam == 0 ? Eigen::Isometry3d::Identity() : s.right_T_left();
  const CameraIntrinsics& ci = cam == 0 ? s.rig.left : s.rig.right;
  TargetView v;
  v.X = c_T_left * t.X;
  v.normal = c_T_left.linear() * T.linear().col(2);  // targets lie flat in their cluster's plane
  v.centre_px = projectPoint(ci, v.X);
  v.ellipse_px = v.centre_px + eccentricityPx(ci, v.X, v.normal, 0.5 * s.layout.dot_diameter_mm);
  return v;
}

DetectionSource projectedCentres(double sigma_px) {
  return [sigma_px](const ReferenceScene& s, const Pose& platform, const std::set<int>& hidden, std::mt19937& rng,
                    Detections& left, Detections& right) {
    std::normal_distribution<double> n(0.0, sigma_px);
    left.clear();
    right.clear();
    const double var = std::max(sigma_px * sigma_px, 1e-8);
    for (const auto& t : s.targets(platform)) {
      if (hidden.count(t.id)) continue;
      TargetDetection d;
      d.id = t.id;
      d.family = s.layout.family;
      d.covariance = Mat2::Identity() * var;
      d.quality = 1.0;
      d.centre = projectPoint(s.rig.left, t.X) + Vec2(n(rng), n(rng));
      left.push_back(d);
      d.centre = projectPoint(s.rig.right, s.rig.R * t.X + s.rig.T) + Vec2(n(rng), n(rng));
      right.push_back(d);
    }
  };
}

}  // namespace stewart::vision::test
