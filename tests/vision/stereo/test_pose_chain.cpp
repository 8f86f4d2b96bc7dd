// Acceptance item 3 of [V2]: the chain of Eq. 16, the Eq. 19 extraction
// including angles near its limits, registration with hidden and bad targets,
// and the covariance propagation.
#include "accuracy_procedure.hpp"
#include "common/yaml_util.hpp"
#include "vision/stereo/pose_measurement.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <limits>

using namespace stewart;
using namespace stewart::vision;
using namespace stewart::vision::test;

namespace {

Eigen::Isometry3d paperBbTee() {
  // The paper's Eq. 15 (rounded to 3 decimals there), re-orthonormalised.
  Eigen::Matrix3d M;
  M << 0.982, 0.189, 0.003, -0.189, 0.982, 0.006, -0.001, -0.007, 1;
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = svd.matrixU() * svd.matrixV().transpose();
  T.translation() = Eigen::Vector3d(402.321, 352.760, 422.012);
  return T;
}

PoseMeasurementModel exactModel(const ReferenceScene& s) {
  BbTee bb_T_ee;
  bb_T_ee.ok = true;
  bb_T_ee.T = s.cam_T_bb().inverse() * s.cam_T_ee();
  return nominalPoseModel(s.rig, s.layout, bb_T_ee);
}

}  // namespace

TEST_CASE("Eq. 16 by hand: bb_T_aa = bb_T_ee · ee_T_aa with the paper's bb_T_ee", "[stereo][chain]") {
  // Scene where {bb} sits so that bb_T_ee is the paper's Eq. 15.
  ReferenceScene s = makeReferenceScene("reference_layout.yaml");
  s.layout.B_T_bb = s.B_T_ee * paperBbTee().inverse();  // pose of {bb} in {B} giving that bb_T_ee
  PoseMeasurementModel m = exactModel(s);
  REQUIRE((m.bb_T_ee.T.matrix() - paperBbTee().matrix()).norm() < 1e-9);
  std::mt19937 rng(2);
  Detections l, r;
  Pose p = s.home;
  p.t += Eigen::Vector3d(12, -7, 20);
  p.angles = Eigen::Vector3d(deg2rad(-4), deg2rad(3), deg2rad(2));
  projectedCentres(0.0)(s, p, {}, rng, l, r);
  PoseMeasurementData d;
  const PoseMeasurement pm = measurePose(m, d, l, r);
  REQUIRE(pm.ok());
  // ee_T_aa from the true frames, then the product of Eq. 16 by hand.
  const Eigen::Isometry3d ee_T_aa = s.cam_T_ee().inverse() * s.cam_T_aa(p);
  const Eigen::Matrix4d bb_T_aa = paperBbTee().matrix() * ee_T_aa.matrix();
  CHECK((pm.ee_T_aa.matrix() - ee_T_aa.matrix()).norm() < 1e-6);
  CHECK((pm.bb_T_aa.matrix() - bb_T_aa).norm() < 1e-6);
  // B_T_A = B_T_bb · bb_T_aa · (A_T_aa)⁻¹ is the commanded pose.
  CHECK((pm.pose.t - p.t).norm() < 1e-6);
  CHECK((pm.pose.angles - p.angles).norm() < 1e-9);
  // The direct chain ({bb} visible with {aa}) gives the same pose.
  m.chain = PoseMeasurementModel::Chain::Direct;
  const PoseMeasurement pd = measurePose(m, d, l, r);
  REQUIRE(pd.ok());
  CHECK((pd.pose.t - p.t).norm() < 1e-6);
}

TEST_CASE("Eq. 19 through the measurement: angles near its limits and gimbal lock", "[stereo][chain]") {
  // A fixed transform A_T_aa turns the level platform into any orientation of
  // {A}; the targets stay where they are, only Eq. 19's input changes.
  ReferenceScene s = makeReferenceScene("reference_layout.yaml");
  std::mt19937 rng(4);
  Detections l, r;
  projectedCentres(0.0)(s, s.home, {}, rng, l, r);
  struct Case {
    double a, b, g;
  };
  for (const Case c : {Case{10, 89.9, -20}, Case{-179.9, 0.5, 179.9}, Case{179.99, -89.9, -179.99}, Case{0, 89.5, 0},
                       Case{45, -45, 135}}) {
    const Eigen::Vector3d want(deg2rad(c.a), deg2rad(c.b), deg2rad(c.g));
    Pose target = s.home;
    target.angles = want;
    // B_T_A = home · (A_T_aa)⁻¹ with the true B_T_aa = home: A_T_aa = target⁻¹ · home.
    PoseMeasurementModel m = exactModel(s);
    m.layout.A_T_aa = toIsometry(target).inverse() * toIsometry(s.home);
    PoseMeasurementData d;
    const PoseMeasurement pm = measurePose(m, d, l, r);
    INFO("alpha, beta, gamma = " << c.a << ", " << c.b << ", " << c.g);
    REQUIRE(pm.ok());
    for (int k = 0; k < 3; ++k) CHECK(std::abs(wrapAngle(pm.pose.angles[k] - want[k])) < 1e-7);
  }
  // β = 90°: α and γ are not separable; the pose is invalid with the reason.
  Pose lock = s.home;
  lock.angles = Eigen::Vector3d(0.3, M_PI / 2, 0.2);
  PoseMeasurementModel m = exactModel(s);
  m.layout.A_T_aa = toIsometry(lock).inverse() * toIsometry(s.home);
  PoseMeasurementData d;
  const PoseMeasurement pm = measurePose(m, d, l, r);
  CHECK(pm.status == PoseStatus::GimbalLock);
  CHECK(std::string(toString(pm.status)).find("gimbal") != std::string::npos);
}

TEST_CASE("registration: hidden target, bad target, too few, collinear", "[stereo][chain]") {
  const ReferenceScene s = makeReferenceScene("reference_layout.yaml");
  std::mt19937 rng(6);
  const PoseMeasurementModel m = surveyedModel(s, projectedCentres(0.01), rng, 30);
  Detections l, r;
  PoseMeasurementData d;
  Pose p = s.home;
  p.t += Eigen::Vector3d(5, 5, -10);
  // One {aa} target hidden: still a pose, from 3 targets.
  projectedCentres(0.01)(s, p, {16}, rng, l, r);
  PoseMeasurement pm = measurePose(m, d, l, r);
  REQUIRE(pm.ok());
  CHECK(pm.aa.used == 3);
  CHECK((pm.pose.t - p.t).norm() < 0.1);
  // One bad target (its left centre 1.5 px off along the epipolar direction
  // keeps the triangulation residual small but moves the point): dropped.
  projectedCentres(0.01)(s, p, {}, rng, l, r);
  for (auto& t : l)
    if (t.id == 17) t.centre.x() += 1.5;
  pm = measurePose(m, d, l, r);
  REQUIRE(pm.ok());
  CHECK(pm.aa.used == 3);
  CHECK(pm.aa.rejected_ids[0] == 17);
  CHECK((pm.pose.t - p.t).norm() < 0.1);
  // Two hidden: too few.
  projectedCentres(0.01)(s, p, {15, 16}, rng, l, r);
  pm = measurePose(m, d, l, r);
  CHECK(pm.status == PoseStatus::NoPlatform);
  CHECK(pm.aa.status == RegistrationStatus::TooFewTargets);
  // {ee} hidden: no reference.
  projectedCentres(0.01)(s, p, {36, 37, 38, 39}, rng, l, r);
  CHECK(measurePose(m, d, l, r).status == PoseStatus::NoReference);
  // Collinear: a survey of 5 targets, 3 of them on a line, the others hidden.
  ClusterSurvey line = m.aa;
  line.def.ids = {15, 16, 17};
  line.local = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(10, 0, 0), Eigen::Vector3d(20, 0, 0)};
  std::vector<TriangulatedPoint> pts(3);
  for (int k = 0; k < 3; ++k) {
    pts[static_cast<std::size_t>(k)].id = 15 + k;
    pts[static_cast<std::size_t>(k)].X = Eigen::Vector3d(10.0 * k, 0, 1500);
    pts[static_cast<std::size_t>(k)].covariance = Eigen::Matrix3d::Identity() * 1e-4;
  }
  CHECK(registerCluster(line, pts).status == RegistrationStatus::Collinear);
  // No bb_T_ee yet.
  PoseMeasurementModel nob = m;
  nob.bb_T_ee.ok = false;
  projectedCentres(0.01)(s, p, {}, rng, l, r);
  CHECK(measurePose(nob, d, l, r).status == PoseStatus::NoBbTee);
}

TEST_CASE("covariance propagation: adjoint identity and Eq. 19 Jacobian", "[stereo][chain]") {
  Pose p;
  p.t = Eigen::Vector3d(30, -20, 515);
  p.angles = Eigen::Vector3d(0.2, -0.3, 0.4);
  const Eigen::Isometry3d T = toIsometry(p);
  auto expLeft = [](const Vec6& xi) {
    Eigen::Isometry3d E = Eigen::Isometry3d::Identity();
    const double a = xi.tail<3>().norm();
    if (a > 0) E.linear() = Eigen::AngleAxisd(a, xi.tail<3>() / a).toRotationMatrix();
    E.translation() = xi.head<3>();
    return E;
  };
  Vec6 xi;
  xi << 1e-4, -2e-4, 3e-4, 2e-6, -1e-6, 3e-6;
  // T·exp(ξ)·T⁻¹ ≈ exp(Ad_T ξ) (first order: the difference is second order,
  // ≈ 1e-6 of the perturbation, while a wrong adjoint is off by its size).
  const Eigen::Isometry3d lhs = T * expLeft(xi) * T.inverse();
  const Eigen::Isometry3d rhs = expLeft(adjoint(T) * xi);
  CHECK((lhs.matrix() - rhs.matrix()).norm() < 1e-5 * (adjoint(T) * xi).norm());
  // poseCovariance(T, I) = G·Gᵀ with G the Jacobian of (t, α, β, γ) w.r.t. ξ; check G by differences.
  Mat6 G;
  for (int k = 0; k < 6; ++k) {
    Vec6 e = Vec6::Zero();
    e[k] = 1e-7;
    Pose a, b;
    REQUIRE(poseFromIsometry(expLeft(e) * T, a).ok);
    REQUIRE(poseFromIsometry(expLeft(-e) * T, b).ok);
    G.col(k) = (a.vector() - b.vector()) / 2e-7;
  }
  const Mat6 GG = G * G.transpose();
  CHECK((poseCovariance(T, Mat6::Identity()) - GG).norm() < 1e-8 * GG.norm());
}

TEST_CASE("reference window: averages a static reference, restarts when the cameras move", "[stereo][chain]") {
  ReferenceScene s = makeReferenceScene("reference_layout.yaml");
  std::mt19937 rng(8);
  PoseMeasurementModel m = surveyedModel(s, projectedCentres(0.01), rng, 30);
  m.reference_window = 20;
  PoseMeasurementData d;
  Detections l, r;
  PoseMeasurement pm;
  for (int k = 0; k < 30; ++k) {
    projectedCentres(0.01)(s, s.home, {}, rng, l, r);
    pm = measurePose(m, d, l, r);
  }
  CHECK(pm.reference_frames == 20);
  CHECK(d.reference_resets == 0);
  // The cameras are bumped by 0.5 mm: the gate restarts the window, the pose stays right.
  s.B_T_cam.translation() += Eigen::Vector3d(0.5, 0, 0);
  projectedCentres(0.01)(s, s.home, {}, rng, l, r);
  pm = measurePose(m, d, l, r);
  CHECK(d.reference_resets == 1);
  CHECK(pm.reference_frames == 1);
  CHECK((pm.pose.t - s.home.t).norm() < 0.1);
}

TEST_CASE("garbage detections never crash the measurement", "[stereo][chain]") {
  const ReferenceScene s = makeReferenceScene("reference_layout.yaml");
  std::mt19937 rng(31);
  const PoseMeasurementModel m = surveyedModel(s, projectedCentres(0.01), rng, 10);
  PoseMeasurementData d;
  std::uniform_real_distribution<double> u(-1, 1);
  std::uniform_int_distribution<int> id(10, 60), count(0, 30), kind(0, 9);
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  int ok = 0;
  for (int k = 0; k < 300; ++k) {
    Detections l, r;
    // Start from a real pair now and then, so that some frames are nearly valid.
    if (k % 3 == 0) projectedCentres(0.01)(s, s.home, {}, rng, l, r);
    for (Detections* side : {&l, &r}) {
      const int n = count(rng);
      for (int i = 0; i < n; ++i) {
        TargetDetection t;
        t.id = id(rng);
        switch (kind(rng)) {
          case 0: t.centre = Vec2(nan, 3); break;
          case 1: t.centre = Vec2(inf, -inf); break;
          case 2: t.centre = Vec2(1e12, -1e12); break;
          case 3: t.covariance = Mat2::Zero(); t.centre = Vec2(1024 + 900 * u(rng), 768 + 700 * u(rng)); break;
          case 4: t.covariance << 1, 2, 2, 1; t.centre = Vec2(1024, 768); break;  // not positive definite
          default: t.centre = Vec2(1024 + 1024 * u(rng), 768 + 768 * u(rng));
        }
        side->push_back(t);
      }
    }
    const PoseMeasurement pm = measurePose(m, d, l, r);
    if (pm.ok()) {
      ++ok;
      CHECK(pm.pose.allFinite());
    } else {
      CHECK(std::string(toString(pm.status)).size() > 2);
    }
  }
  SUCCEED("valid poses among 300 garbage frames: " << ok);
}

TEST_CASE("bb_T_ee file: unknown and duplicate keys are warned with file:line ([R1] item 9)", "[stereo][yaml]") {
  BbTee b;
  b.T = paperBbTee();
  b.covariance = Mat6::Identity() * 1e-4;
  b.frames = 12;
  b.ok = true;
  const std::string text = bbTeeToYaml(b);
  const std::string path = (std::filesystem::temp_directory_path() / "stewart_keys_bb_T_ee.yaml").string();
  std::ofstream(path) << text;
  {
    stewart::yaml::WarningCollector w;
    loadBbTee(path);
    CHECK(w.messages().empty());
  }
  const auto n = static_cast<int>(std::count(text.begin(), text.end(), '\n'));
  std::ofstream(path) << text << "frames: 3\ntranslation_mm: [1, 2, 3]\n";
  stewart::yaml::WarningCollector w;
  const BbTee back = loadBbTee(path);
  INFO(w.text());
  REQUIRE(w.messages().size() == 2);
  CHECK(w.messages()[0].rfind(path + ":" + std::to_string(n + 1) + ": frames: given twice (also at line 3)", 0) == 0);
  CHECK(w.messages()[1].rfind(path + ":" + std::to_string(n + 2) + ": translation_mm: unknown key", 0) == 0);
  CHECK(back.frames == 12);
}
