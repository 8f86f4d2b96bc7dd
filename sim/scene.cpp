#include "sim/scene.hpp"

#include "kinematics/geometry_yaml.hpp"

#include <random>

namespace stewart::sim {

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

namespace {
// The reference construction's left camera position and aim point in {B}.
void referenceCameraPlacement(Eigen::Vector3d& C, Eigen::Vector3d& P) {
  P = Eigen::Vector3d(0, 0, 250);
  const double el = deg2rad(35.0);
  const Eigen::Vector3d M = P + 1700.0 * Eigen::Vector3d(0, -std::cos(el), std::sin(el));
  C = M - Eigen::Vector3d(400, 0, 0);
}
}  // namespace

vision::StereoRig referenceRigByConstruction(Eigen::Isometry3d* B_T_cam) {
  // Seen from the −y side at 35° elevation, the pair's midpoint 1700 mm from a
  // point P 250 mm above the base plate (so that base and platform targets are
  // both in view); the platform centre at home (0, 0, 520) is then 1.56 m from
  // the cameras. Baseline 800 mm along x; each camera toed in on P.
  Eigen::Vector3d C, P;
  referenceCameraPlacement(C, P);
  const Eigen::Isometry3d L = lookAt(C, P);
  const Eigen::Isometry3d R = lookAt(C + Eigen::Vector3d(800, 0, 0), P);
  vision::StereoRig rig;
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

Eigen::Isometry3d defaultToolPose(const vision::TargetLayout& layout) {
  // A rigid horizontal bar on its own stand in front of the platform (between
  // it and the cameras, below their lines of sight), 450 mm above the base
  // plate; its x axis along the base's x, centred on x = 0.
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const int k = layout.ee.indexOf(layout.ee.x_toward_id);
  const double len = k >= 0 ? layout.ee.nominal[static_cast<std::size_t>(k)].x() : 0.0;
  T.translation() = Eigen::Vector3d(-0.5 * len, -350, 450);
  return T;
}

Eigen::Vector3d Scene::trueInCluster(Cluster c, std::size_t k) const {
  switch (c) {
    case Cluster::bb: return layout.bb.nominal[k] + (k < bb_error.size() ? bb_error[k] : Eigen::Vector3d::Zero());
    case Cluster::aa: return layout.aa.nominal[k] + (k < aa_error.size() ? aa_error[k] : Eigen::Vector3d::Zero());
    case Cluster::ee: break;
  }
  return layout.ee.nominal[k];
}

std::vector<Scene::Target> Scene::targets(const Pose& platform) const {
  std::vector<Target> out;
  const Eigen::Isometry3d cam_bb = cam_T_bb(), cam_ee = cam_T_ee(), cam_aa = cam_T_aa(platform);
  for (std::size_t k = 0; k < layout.bb.ids.size(); ++k)
    out.push_back({layout.bb.ids[k], cam_bb * trueInCluster(Cluster::bb, k), Cluster::bb});
  for (std::size_t k = 0; k < layout.ee.ids.size(); ++k)
    out.push_back({layout.ee.ids[k], cam_ee * trueInCluster(Cluster::ee, k), Cluster::ee});
  for (std::size_t k = 0; k < layout.aa.ids.size(); ++k)
    out.push_back({layout.aa.ids[k], cam_aa * trueInCluster(Cluster::aa, k), Cluster::aa});
  return out;
}

Eigen::Isometry3d Scene::cam_T_bb() const { return B_T_cam.inverse() * layout.B_T_bb * bb_offset; }
Eigen::Isometry3d Scene::cam_T_ee() const { return B_T_cam.inverse() * B_T_ee; }
Eigen::Isometry3d Scene::cam_T_aa(const Pose& platform) const {
  return B_T_cam.inverse() * toIsometry(platform) * layout.A_T_aa * aa_offset;
}

Eigen::Isometry3d Scene::right_T_left() const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = rig.R;
  T.translation() = rig.T;
  return T;
}

void Scene::applyEffects(const SceneEffects& e) {
  std::mt19937_64 rng(e.seed ^ 0x5ce11e5ULL);
  std::normal_distribution<double> n(0.0, 1.0);
  auto draw = [&](std::size_t count, double sigma) {
    std::vector<Eigen::Vector3d> v(count, Eigen::Vector3d::Zero());
    for (auto& x : v) {
      const Eigen::Vector3d d(n(rng), n(rng), n(rng));  // always drawn: the streams stay aligned
      if (sigma > 0) x = sigma * d;
    }
    return v;
  };
  bb_error = draw(layout.bb.ids.size(), e.base_target_sigma_mm);
  aa_error = draw(layout.aa.ids.size(), e.platform_target_sigma_mm);
  bb_offset = toIsometry(e.bb_offset);
  aa_offset = toIsometry(e.aa_offset);
}

Scene makeScene(const SceneFiles& f, const SceneOptions& opt, const Geometry* truth) {
  Scene s;
  s.rig = vision::readStereoRig(f.stereo_calibration);
  s.layout = vision::loadTargetLayout(f.target_layout);
  const Geometry nominal = loadGeometry(f.platform);
  s.home = nominal.home;
  s.geometry = truth ? *truth : nominal;
  if (nominal.limits.leg_diameter) s.leg_diameter_mm = *nominal.limits.leg_diameter;
  Eigen::Vector3d C, P;
  referenceCameraPlacement(C, P);
  if (opt.camera_position.allFinite()) {
    C = opt.camera_position;
    P = opt.camera_look_at;
  }
  s.B_T_cam = lookAt(C, P);
  s.B_T_ee = opt.tool_pose_set ? toIsometry(opt.tool_pose) : defaultToolPose(s.layout);
  s.plate_radius_mm = opt.plate_radius_mm;
  s.plate_thickness_mm = opt.plate_thickness_mm;
  return s;
}

}  // namespace stewart::sim
