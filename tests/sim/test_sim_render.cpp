// The simulated cameras of stewart-sim ([E1]): rendered pairs go through the
// [V1] detector and the [V2] pose measurement (vision's "stereo pair → pose" unit) and give back the true pose;
// the platform body hides base targets where it stands in their line of sight.
#include "kinematics/geometry_yaml.hpp"
#include "kinematics/pose_set.hpp"
#include "kinematics/schedule_io.hpp"
#include "sim/render.hpp"
#include "sim/simulator.hpp"
#include "vision/stereo/stereo_pose.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <cstdio>
#include <cstdlib>
#include <opencv2/imgcodecs.hpp>

using namespace stewart;
using namespace stewart::sim;

namespace {

struct Rig {
  SimConfig cfg = loadSimConfig(std::string(STEWART_SOURCE_DIR) + "/config/rig.yaml");
  Geometry nominal = loadGeometry(cfg.files.platform);
  Scene scene = makeScene(cfg.files, cfg.scene, &nominal);
};

// vision's "stereo pair → pose" unit with the daemon's detector settings (polarity light) and bb_T_ee as
// the survey would find it: the true relative pose (Eq. 15).
vision::StereoPoseModel modelOf(const Scene& s, vision::StereoPoseOptions o = {}) {
  o.bb_T_ee_frames = 0;
  vision::StereoPoseModel m = vision::makeStereoPoseModel(s.rig, s.layout, o);
  m.pose.bb_T_ee.ok = true;
  m.pose.bb_T_ee.T = s.cam_T_bb().inverse() * s.cam_T_ee();
  m.pose.chain = vision::PoseMeasurementModel::Chain::ViaEe;
  return m;
}

vision::targets::DetectorOptions detectorOptions(const Scene& s) { return vision::detectorOptionsFor(s.layout, {}); }

bool has(const vision::Detections& d, int id) {
  return std::any_of(d.begin(), d.end(), [&](const auto& t) { return t.id == id; });
}

}  // namespace

TEST_CASE("sim cameras: detector finds every visible target and the pose measurement recovers the true pose") {
  Rig r;
  StereoRenderer renderer(r.scene, r.cfg.render);
  const vision::StereoPoseModel model = modelOf(r.scene);
  vision::StereoPoseData data(model);
  std::mt19937_64 rng(11);
  std::vector<Pose> poses{r.scene.home};
  PoseSetSpec box;  // the [V2] accuracy range: ±30 mm, ±5°
  box.position_half_range = Vec3(30, 30, 30);
  box.orientation_half_range = Vec3::Constant(deg2rad(5.0));
  for (const Pose& p : randomWorkspacePoses(r.nominal, box, 5, rng)) poses.push_back(p);
  cv::Mat l, rt;
  double worst_mm = 0, worst_deg = 0;
  for (std::size_t k = 0; k < poses.size(); ++k) {
    ViewInfo li, ri;
    renderer.render(poses[k], k, l, rt, &li, &ri);
    const vision::StereoPoseResult& res = vision::measureStereoPose(model, data, l, rt);
    const vision::Detections &L = res.detections[0], &R = res.detections[1];
    for (int id : li.painted) {
      INFO("left, pose " << k << ", target " << id);
      CHECK(has(L, id));
    }
    for (int id : ri.painted) {
      INFO("right, pose " << k << ", target " << id);
      CHECK(has(R, id));
    }
    for (const auto& d : L) CHECK(std::find(li.painted.begin(), li.painted.end(), d.id) != li.painted.end());
    const vision::PoseMeasurement& m = res.measurement;
    INFO("pose " << k << ": " << vision::toString(m.status));
    REQUIRE(m.ok());
    const Vec6 d = poseDifference(m.pose, poses[k]);
    worst_mm = std::max(worst_mm, d.head<3>().norm());
    worst_deg = std::max(worst_deg, rad2deg(d.tail<3>().norm()));
  }
  INFO("worst " << worst_mm << " mm, " << worst_deg << " deg");
  // Bound 0.05 mm / 0.01° (measured: 0.014 mm / 0.003°), ±30 mm, ±5° about home, with
  // clutter, plate texture, legs and occlusion; bb_T_ee exact (the survey's job).
  CHECK(worst_mm < 0.05);
  CHECK(worst_deg < 0.01);
  WARN("sim pose measurement: worst " << worst_mm << " mm, " << worst_deg << " deg over " << poses.size() << " poses");
}

// Optics before pixels (render.hpp): without noise, the detected centres against the projections of the true
// target centres, over home and 5 random poses, every painted target in both cameras. Blurring the finished
// pixels instead (optical_oversample 0) leaves the sub-pixel-phase bias of the sampled kernel; the default
// (2 x 2, dots at 16) is as good as 4 x 4 with every edge sampled finer: what is left (measured 0.0057 px,
// blurred pixels 0.0080 px) is the detector's and the 8-bit quantisation's, not the renderer's. The pose measured
// from those centres (bb_T_ee exact) has a systematic error too.
TEST_CASE("sim cameras: optics-first rendering leaves no sub-pixel bias in the dot centres") {
  Rig r;
  std::mt19937_64 rng(3);
  std::vector<Pose> poses{r.scene.home};
  PoseSetSpec box;
  box.position_half_range = Vec3(30, 30, 30);
  box.orientation_half_range = Vec3::Constant(deg2rad(5.0));
  for (const Pose& p : randomWorkspacePoses(r.nominal, box, 5, rng)) poses.push_back(p);
  vision::targets::RingTargetDetector det(detectorOptions(r.scene));
  const vision::StereoPoseModel model = modelOf(r.scene);
  vision::StereoPoseData data(model);
  double pose_rms_mm = 0;  // of the last call: the systematic pose error (no noise to average away)
  auto centreRms = [&](int oversample, int& n) {
    RenderOptions o = r.cfg.render;
    o.noise_sigma = 0;
    o.optical_oversample = oversample;
    if (oversample > 2) {  // the reference: finer everywhere
      o.supersample = 16;
      o.dot_supersample = 64;
    }
    StereoRenderer renderer(r.scene, o);
    cv::Mat img[2];
    double sum = 0, pose2 = 0;
    n = 0;
    for (std::size_t k = 0; k < poses.size(); ++k) {
      renderer.render(poses[k], k, img[0], img[1]);
      const vision::StereoPoseResult& res = vision::measureStereoPose(model, data, img[0], img[1]);
      if (res.measurement.ok()) pose2 += poseDifference(res.measurement.pose, poses[k]).head<3>().squaredNorm();
      for (int c = 0; c < 2; ++c) {
        const vision::CameraIntrinsics& cam = c == 0 ? r.scene.rig.left : r.scene.rig.right;
        const Eigen::Isometry3d cam_T_left = c == 0 ? Eigen::Isometry3d::Identity() : r.scene.right_T_left();
        const vision::Detections d = det.detect(img[c]);
        for (const auto& t : r.scene.targets(poses[k]))
          for (const auto& x : d)
            if (x.id == t.id) {
              sum += (x.centre - vision::projectPoint(cam, cam_T_left * t.X)).squaredNorm();
              ++n;
            }
      }
    }
    pose_rms_mm = std::sqrt(pose2 / static_cast<double>(poses.size()));
    return std::sqrt(sum / std::max(1, n));
  };
  int n_optics = 0, n_pixels = 0, n_fine = 0;
  const double optics = centreRms(r.cfg.render.optical_oversample, n_optics);
  const double optics_pose_mm = pose_rms_mm;
  const double pixels = centreRms(0, n_pixels);
  const double pixels_pose_mm = pose_rms_mm;
  const double fine = centreRms(4, n_fine);
  WARN("pose error RMS without noise (bb_T_ee exact): optics first " << optics_pose_mm << " mm, blurred pixels "
       << pixels_pose_mm << " mm, 4 x 4 " << pose_rms_mm << " mm");
  WARN("centre error RMS without noise: optics first " << optics << " px (" << n_optics << " centres), 4 x 4 and finer "
       << fine << " px, blurred pixels " << pixels << " px (" << n_pixels << ")");
  CHECK(r.cfg.render.optical_oversample == 2);
  CHECK(n_optics == n_pixels);
  CHECK(n_optics == n_fine);
  CHECK(n_optics > 100);
  CHECK(optics < 0.8 * pixels);
  CHECK(optics < 1.05 * fine);
  // The measured pose's systematic error (no noise; measured 1.8 um optics first, 1.4 um 4 x 4, 9.3 um blurring
  // pixels): what a sample keeps however many frames are averaged.
  CHECK(optics_pose_mm < 0.5 * pixels_pose_mm);
}

TEST_CASE("sim cameras: the platform body hides base targets in some poses - and they are not detected") {
  Rig r;
  StereoRenderer renderer(r.scene, r.cfg.render);
  // Over the paper's 72-pose grid, find a pose where a base target is hidden in the left view.
  const PoseSet set = gridPoseSet(r.nominal, PoseSetSpec{});
  ViewInfo li, ri;
  cv::Mat l, rt;
  bool found = false;
  Pose hidden_pose;
  int hidden_id = -1;
  for (const Pose& p : set.poses) {
    // Visibility alone (cheap): segments from the left camera centre to the base targets.
    const Eigen::Vector3d C = r.scene.B_T_cam.translation();
    for (std::size_t k = 0; k < r.scene.layout.bb.ids.size() && !found; ++k) {
      if (r.scene.layout.bb.ids[k] != 53) continue;  // the one behind the platform: hidden by the plate in some poses
      const Eigen::Vector3d X = r.scene.layout.B_T_bb * r.scene.trueInCluster(Scene::Cluster::bb, k);
      if (segmentBlocked(r.scene, toIsometry(p), C, X)) {
        found = true;
        hidden_pose = p;
        hidden_id = r.scene.layout.bb.ids[k];
      }
    }
    if (found) break;
  }
  REQUIRE(found);
  renderer.render(hidden_pose, 1, l, rt, &li, &ri);
  CHECK(std::find(li.hidden.begin(), li.hidden.end(), hidden_id) != li.hidden.end());
  vision::targets::RingTargetDetector det(detectorOptions(r.scene));
  const vision::Detections L = det.detect(l);
  CHECK_FALSE(has(L, hidden_id));
  // The platform and tool targets are still all there: the pose goes through {ee}.
  INFO("hidden " << hidden_id << " at " << hidden_pose.t.transpose() << " / " << hidden_pose.angles.transpose());
  for (int id : r.scene.layout.aa.ids) CHECK(has(L, id));
  for (int id : r.scene.layout.ee.ids) CHECK(has(L, id));
  // With the platform removed (the bb_T_ee survey) every base target is seen.
  renderer.render(hidden_pose, 2, l, rt, &li, &ri, false);
  INFO("without the platform, hidden " << (li.hidden.empty() ? -1 : li.hidden[0]) << " / " << (ri.hidden.empty() ? -1 : ri.hidden[0]));
  CHECK(li.hidden.empty());
  CHECK(ri.hidden.empty());
  const vision::Detections L2 = det.detect(l);
  for (int id : r.scene.layout.bb.ids) CHECK(has(L2, id));
  for (int id : r.scene.layout.aa.ids) CHECK_FALSE(has(L2, id));
}

TEST_CASE("sim cameras: same seed and frame give the same images - another frame other noise") {
  Rig r;
  StereoRenderer a(r.scene, r.cfg.render), b(r.scene, r.cfg.render);
  cv::Mat l1, r1, l2, r2, l3, r3;
  a.render(r.scene.home, 5, l1, r1);
  b.render(r.scene.home, 5, l2, r2);
  a.render(r.scene.home, 6, l3, r3);
  CHECK(cv::norm(l1, l2, cv::NORM_INF) == 0);
  CHECK(cv::norm(r1, r2, cv::NORM_INF) == 0);
  CHECK(cv::norm(l1, l3, cv::NORM_INF) > 0);
}

TEST_CASE("sim cameras: write the pairs of the accuracy test as PNG", "[.debug]") {
  Rig r;
  StereoRenderer renderer(r.scene, r.cfg.render);
  std::mt19937_64 rng(11);
  std::vector<Pose> poses{r.scene.home};
  for (const Pose& p : randomWorkspacePoses(r.nominal, PoseSetSpec{}, 5, rng)) poses.push_back(p);
  cv::Mat l, rt;
  for (std::size_t k = 0; k < poses.size(); ++k) {
    renderer.render(poses[k], k, l, rt);
    const std::string base = (std::filesystem::temp_directory_path() / ("sim_pose" + std::to_string(k))).string();
    cv::imwrite(base + "_l.png", l);
    cv::imwrite(base + "_r.png", rt);
    std::printf("pose %zu: %.1f %.1f %.1f mm, %.2f %.2f %.2f deg\n", k, poses[k].t.x(), poses[k].t.y(), poses[k].t.z(),
                rad2deg(poses[k].angles.x()), rad2deg(poses[k].angles.y()), rad2deg(poses[k].angles.z()));
  }
}

TEST_CASE("sim cameras: detection over the 72-pose grid", "[.debug]") {
  Rig r;
  if (const char* e = std::getenv("SIM_ELEV_DEG")) {  // e.g. 35: the [V2] tests' construction
    const double el = deg2rad(std::atof(e));
    const Eigen::Vector3d P(0, 0, 250);
    r.scene.B_T_cam = lookAt(P + 1700.0 * Eigen::Vector3d(0, -std::cos(el), std::sin(el)) - Eigen::Vector3d(400, 0, 0), P);
  }
  RenderOptions ro = r.cfg.render;
  if (const char* e = std::getenv("SIM_BACKING")) ro.backing_radius_factor = std::atof(e);
  StereoRenderer renderer(r.scene, ro);
  vision::targets::RingTargetDetector det(detectorOptions(r.scene));
  const PoseSet set = gridPoseSet(r.nominal, PoseSetSpec{});
  cv::Mat l, rt;
  int missed = 0, hidden = 0;
  for (std::size_t k = 0; k < set.poses.size(); ++k) {
    ViewInfo li, ri;
    renderer.render(set.poses[k], k, l, rt, &li, &ri);
    for (int c = 0; c < 2; ++c) {
      const vision::Detections D = det.detect(c == 0 ? l : rt);
      const ViewInfo& v = c == 0 ? li : ri;
      hidden += static_cast<int>(v.hidden.size());
      for (int id : v.hidden) std::printf("hidden %d\n", id);
      for (int id : v.outside) std::printf("outside %d\n", id);
      for (int id : v.painted)
        if (!has(D, id)) {
          ++missed;
          std::printf("pose %zu cam %d: missed %d (angles %.1f %.1f %.1f)\n", k, c, id, rad2deg(set.poses[k].angles.x()),
                      rad2deg(set.poses[k].angles.y()), rad2deg(set.poses[k].angles.z()));
        }
    }
  }
  std::printf("missed %d, hidden %d over %zu poses\n", missed, hidden, set.poses.size());
}

TEST_CASE("sim scene: effects are off by default and installation errors and frame offsets move the true targets only") {
  Rig r;
  Scene s = r.scene;
  const auto before = s.targets(s.home);
  s.applyEffects(SceneEffects{});
  const auto same = s.targets(s.home);
  for (std::size_t k = 0; k < before.size(); ++k) CHECK((before[k].X - same[k].X).norm() == 0.0);
  SceneEffects e;
  e.platform_target_sigma_mm = 0.2;
  e.base_target_sigma_mm = 0.1;
  e.bb_offset.t = Vec3(1, 0, 0);
  e.aa_offset.angles = Vec3(0, 0, deg2rad(0.5));
  s.applyEffects(e);
  const auto moved = s.targets(s.home);
  double aa = 0, bb = 0, ee = 0;
  for (std::size_t k = 0; k < before.size(); ++k) {
    const double d = (before[k].X - moved[k].X).norm();
    (before[k].cluster == Scene::Cluster::aa ? aa : before[k].cluster == Scene::Cluster::bb ? bb : ee) += d;
  }
  CHECK(aa > 0.1);
  CHECK(bb > 3.0);  // 1 mm offset on each of 4 targets plus the installation errors
  CHECK(ee == 0.0);
  // What the daemon is told does not change.
  CHECK(s.layout.bb.nominal[0] == r.scene.layout.bb.nominal[0]);
  CHECK(s.layout.B_T_bb.isApprox(r.scene.layout.B_T_bb));
}

namespace {
Eigen::Vector3d envVec3(const char* name, const Eigen::Vector3d& dflt) {
  const char* e = std::getenv(name);
  if (!e) return dflt;
  Eigen::Vector3d v;
  if (std::sscanf(e, "%lf,%lf,%lf", &v.x(), &v.y(), &v.z()) != 3) return dflt;
  return v;
}
}  // namespace

// The poses the demo measures: the repeatability pose of Table 2, home, and every pose of
// config/schedules/reference.yaml, through the daemon's detector settings. Env overrides to try
// placements: SIM_CAM_POS, SIM_CAM_LOOK, SIM_TOOL ("x,y,z" in {B}), SIM_FRAMES (frames per pose).
TEST_CASE("sim cameras: the demo's poses over the reference schedule", "[.debug]") {
  Rig r;
  r.scene.B_T_cam = lookAt(envVec3("SIM_CAM_POS", r.scene.B_T_cam.translation()),
                           envVec3("SIM_CAM_LOOK", r.cfg.scene.camera_look_at));
  r.scene.B_T_ee.translation() = envVec3("SIM_TOOL", r.scene.B_T_ee.translation());
  const int frames = std::getenv("SIM_FRAMES") ? std::atoi(std::getenv("SIM_FRAMES")) : 1;
  StereoRenderer renderer(r.scene, r.cfg.render);
  vision::StereoPoseOptions o;
  o.threshold_offset = 20;
  o.min_dot_diameter_px = 14;
  const vision::StereoPoseModel model = modelOf(r.scene, o);
  vision::StereoPoseData data(model);
  const Schedule sched = loadSchedule(std::string(STEWART_SOURCE_DIR) + "/config/schedules/reference.yaml");
  std::vector<Pose> poses;
  Pose rep;
  rep.t = Vec3(62, 57, 514);
  rep.angles = Vec3(deg2rad(-14), deg2rad(12), deg2rad(1));
  poses.push_back(rep);
  poses.push_back(r.scene.home);
  for (const Pose& p : sched.calibration) poses.push_back(p);
  for (const Pose& p : sched.validation) poses.push_back(p);
  const Eigen::Vector3d CL = r.scene.B_T_cam.translation();
  const Eigen::Vector3d CR = (r.scene.B_T_cam * r.scene.right_T_left().inverse()).translation();
  int bad_poses = 0, bad_frames = 0, total = 0;
  double worst_mm = 0, worst_angle = 0, sum_mm = 0;
  std::size_t worst_k = 0;
  int n_ok = 0;
  cv::Mat l, rt;
  for (std::size_t k = 0; k < poses.size(); ++k) {
    // Largest angle between a platform target's normal and its line of sight.
    const Eigen::Isometry3d A = toIsometry(poses[k]) * r.scene.layout.A_T_aa;
    double ang = 0;
    for (const Eigen::Vector3d& X : r.scene.layout.aa.nominal)
      for (const Eigen::Vector3d& C : {CL, CR}) {
        const Eigen::Vector3d P = A * X;
        ang = std::max(ang, rad2deg(std::acos((C - P).normalized().dot(A.linear().col(2)))));
      }
    worst_angle = std::max(worst_angle, ang);
    // The renderer paints the tool in front of everything: it must really be in front of the plate and legs.
    int ee_behind = 0;
    for (std::size_t j = 0; j < r.scene.layout.ee.ids.size(); ++j)
      for (const Eigen::Vector3d& C : {CL, CR})
        ee_behind += segmentBlocked(r.scene, toIsometry(poses[k]), C,
                                    r.scene.B_T_ee * r.scene.trueInCluster(Scene::Cluster::ee, j));
    if (ee_behind) std::printf("pose %zu: %d tool target views behind the plate or a leg\n", k, ee_behind);
    int bad = 0;
    std::string why;
    for (int f = 0; f < frames; ++f) {
      ViewInfo li, ri;
      renderer.render(poses[k], k * 100 + f, l, rt, &li, &ri);
      const vision::StereoPoseResult& res = vision::measureStereoPose(model, data, l, rt);
      const vision::Detections &L = res.detections[0], &R = res.detections[1];
      const vision::PoseMeasurement& m = res.measurement;
      ++total;
      int naa = 0;
      for (int id : r.scene.layout.aa.ids) naa += has(L, id) + has(R, id);
      int nee = 0;
      for (int id : r.scene.layout.ee.ids) nee += has(L, id) + has(R, id);
      if (!m.ok() || naa < 8 || nee < 8) {
        ++bad;
        why = std::string(vision::toString(m.status)) + " aa " + std::to_string(naa) + "/8 ee " + std::to_string(nee) +
              "/8 hidden " + std::to_string(li.hidden.size() + ri.hidden.size()) + " outside " +
              std::to_string(li.outside.size() + ri.outside.size());
      }
      if (m.ok()) {
        const double e = poseDifference(m.pose, poses[k]).head<3>().norm();
        sum_mm += e;
        ++n_ok;
        if (e > worst_mm) worst_mm = e, worst_k = k;
      }
    }
    bad_frames += bad;
    if (bad) ++bad_poses;
    if (bad || k == 0)
      std::printf("pose %zu (%.0f %.0f %.0f, %.1f %.1f %.1f): %d/%d bad, max view angle %.1f deg %s\n", k,
                  poses[k].t.x(), poses[k].t.y(), poses[k].t.z(), rad2deg(poses[k].angles.x()),
                  rad2deg(poses[k].angles.y()), rad2deg(poses[k].angles.z()), bad, frames, ang, why.c_str());
  }
  std::printf("%zu poses: %d with a frame not fully seen (%d of %d frames); worst view angle %.1f deg, position error mean %.4f mm, worst %.4f mm (pose %zu)\n",
              poses.size(), bad_poses, bad_frames, total, worst_angle, sum_mm / std::max(1, n_ok), worst_mm, worst_k);
}
