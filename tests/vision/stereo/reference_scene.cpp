#include "reference_scene.hpp"

#include "kinematics/geometry_yaml.hpp"

namespace stewart::vision::test {

namespace {

// Camera looking from C at P, image y down, x to the right of the view.
Eigen::Isometry3d lookAt(const Eigen::Vector3d& C, const Eigen::Vector3d& P) {
  const Eigen::Vector3d z = (P - C).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();  // B_T_cam
  T.linear().col(0) = x;
  T.linear().col(1) = y;
  T.linear().col(2) = z;
  T.translation() = C;
  return T;
}

}  // namespace

StereoRig referenceRigByConstruction(Eigen::Isometry3d* B_T_cam) {
  // Seen from the −y side at 35° elevation, the pair's midpoint 1700 mm from a
  // point P 250 mm above the base plate (so that base and platform targets are
  // both in view); the platform centre at home (0, 0, 520) is then 1.56 m from
  // the cameras. Baseline 800 mm along x; each camera toed in on P.
  const Eigen::Vector3d P(0, 0, 250);
  const double el = deg2rad(35.0);
  const Eigen::Vector3d M = P + 1700.0 * Eigen::Vector3d(0, -std::cos(el), std::sin(el));
  const Eigen::Isometry3d L = lookAt(M - Eigen::Vector3d(400, 0, 0), P);
  const Eigen::Isometry3d R = lookAt(M + Eigen::Vector3d(400, 0, 0), P);
  StereoRig rig;
  // 2048×1536, 3.45 µm pixels behind a 10.4 mm lens: f ≈ 3000 px; barrel
  // distortion of a C-mount lens (≈ 3 px at the image corners), slight
  // decentring and principal point off the centre.
  rig.left.fx = 3004.2;
  rig.left.fy = 3003.1;
  rig.left.cx = 1031.6;
  rig.left.cy = 760.9;
  rig.left.D = {-0.0921, 0.1384, 1.9e-4, -1.4e-4, -0.0473, 0, 0, 0};
  rig.right.fx = 2996.7;
  rig.right.fy = 2995.9;
  rig.right.cx = 1016.3;
  rig.right.cy = 772.4;
  rig.right.D = {-0.0884, 0.1271, -1.2e-4, 2.3e-4, -0.0391, 0, 0, 0};
  rig.left.width = rig.right.width = 2048;
  rig.left.height = rig.right.height = 1536;
  // X_right = R·X_left + T with X_cam = (B_T_cam)⁻¹·X_B.
  const Eigen::Isometry3d r_T_l = R.inverse() * L;
  rig.R = r_T_l.linear();
  rig.T = r_T_l.translation();
  if (B_T_cam) *B_T_cam = L;
  return rig;
}

ReferenceScene makeReferenceScene(const std::string& layout_file) {
  ReferenceScene s;
  const std::string cfg = std::string(STEWART_SOURCE_DIR) + "/config/";
  s.rig = readStereoRig(cfg + "cameras/reference_stereo.yaml");
  referenceRigByConstruction(&s.B_T_cam);
  s.layout = loadTargetLayout(cfg + "targets/" + layout_file);
  s.home = loadGeometry(cfg + "platforms/reference.yaml").home;
  // Auxiliary tool: a rigid horizontal bar on its own stand in front of the
  // platform (between it and the cameras, below their lines of sight), 450 mm
  // above the base plate; its x axis along the base's x.
  s.B_T_ee.translation() = Eigen::Vector3d(-0.5 * s.layout.ee.nominal[static_cast<std::size_t>(
                                                        s.layout.ee.indexOf(s.layout.ee.x_toward_id))].x(),
                                           -350, 450);
  return s;
}

std::vector<ReferenceScene::Target> ReferenceScene::targets(const Pose& platform) const {
  std::vector<Target> out;
  const Eigen::Isometry3d cam_T_B = B_T_cam.inverse();
  const Eigen::Isometry3d cam_bb = cam_T_bb(), cam_ee = cam_T_ee(), cam_aa = cam_T_aa(platform);
  for (std::size_t k = 0; k < layout.bb.ids.size(); ++k) out.push_back({layout.bb.ids[k], cam_bb * layout.bb.nominal[k]});
  for (std::size_t k = 0; k < layout.ee.ids.size(); ++k) out.push_back({layout.ee.ids[k], cam_ee * layout.ee.nominal[k]});
  for (std::size_t k = 0; k < layout.aa.ids.size(); ++k) out.push_back({layout.aa.ids[k], cam_aa * layout.aa.nominal[k]});
  (void)cam_T_B;
  return out;
}

Eigen::Isometry3d ReferenceScene::cam_T_bb() const { return B_T_cam.inverse() * layout.B_T_bb; }
Eigen::Isometry3d ReferenceScene::cam_T_ee() const { return B_T_cam.inverse() * B_T_ee; }
Eigen::Isometry3d ReferenceScene::cam_T_aa(const Pose& platform) const {
  return B_T_cam.inverse() * toIsometry(platform) * layout.A_T_aa;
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
