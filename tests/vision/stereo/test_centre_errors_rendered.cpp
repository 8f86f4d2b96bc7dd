// Diagnostic of the detector's centres on the rendered reference rig: per
// detection, the error against the projected true centre, split into the
// perspective offset of the imaged ellipse's centre (computed from the true
// circle) and the rest. Hidden tag: build/tests/test_stereo_pose_accuracy_rendered "[.diag]".
#include "accuracy_procedure.hpp"
#include "reference_scene.hpp"
#include "rendered_source.hpp"

#include "vision/stereo/eccentricity.hpp"
#include "vision/stereo/render_view.hpp"
#include "vision/targets/detector.hpp"

#include <catch2/catch.hpp>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <cmath>
#include <cstdlib>
#include <map>
#include <memory>
#include <cstdio>

using namespace stewart;
using namespace stewart::vision;
using namespace stewart::vision::test;


namespace {
// STEWART_DIAG_SCENE=sim: the simulator's placement, else the reference rig.
ReferenceScene diagScene() {
  const char* e = std::getenv("STEWART_DIAG_SCENE");
  return e && std::string(e) == "sim" ? simPlacementScene() : makeReferenceScene("reference_layout.yaml");
}
// Detections at the true imaged ellipse centres (their eccentricity included) plus Gaussian noise σ,
// marked has_ellipse when `ellipse`.
DetectionSource exactEllipseCentres(double sigma, bool ellipse) {
  return [sigma, ellipse](const ReferenceScene& sc, const Pose& platform, const std::set<int>& hidden,
                          std::mt19937& rng, Detections& left, Detections& right) {
    std::normal_distribution<double> n(0.0, sigma);
    left.clear();
    right.clear();
    for (const auto& t : sc.targets(platform)) {
      if (hidden.count(t.id)) continue;
      TargetDetection d;
      d.id = t.id;
      d.family = sc.layout.family;
      d.covariance = d.ellipse_covariance = Mat2::Identity() * std::max(sigma * sigma, 1e-8);
      d.quality = 1;
      d.has_ellipse = ellipse;
      d.centre = d.ellipse_centre = viewOf(sc, t, platform, 0).ellipse_px + Vec2(n(rng), n(rng));
      left.push_back(d);
      d.centre = d.ellipse_centre = viewOf(sc, t, platform, 1).ellipse_px + Vec2(n(rng), n(rng));
      right.push_back(d);
    }
  };
}
}  // namespace

TEST_CASE("rendered reference rig: bias and noise of the ellipse centres", "[.diag]") {
  const ReferenceScene s = diagScene();
  const double rho = 0.5 * s.layout.dot_diameter_mm;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  targets::DetectorOptions o;
  o.bits = s.layout.bits;
  o.polarity = targets::Polarity::Light;
  targets::RingTargetDetector det(o);
  const int seeds = 12;
  RenderSettings rs;
  if (const char* e = std::getenv("STEWART_DIAG_SUPERSAMPLE")) rs.dot_supersample = std::atoi(e);
  double s_bias = 0, s_noise = 0, worst = 0, s_hell = 0, s_hc = 0;
  int nb = 0, nn = 0, nh = 0;
  for (int k = 0; k < 4; ++k) {
    Pose p = s.home;
    if (k > 0) {
      p.t += Eigen::Vector3d(30 * u(rng), 30 * u(rng), 30 * u(rng));
      p.angles += Eigen::Vector3d(u(rng), u(rng), u(rng)) * (5 * M_PI / 180);
    }
    std::map<int, std::vector<Vec2>> err[2];
    for (int sd = 0; sd < seeds; ++sd) {
      cv::Mat l, r;
      renderPair(s, p, {}, 1000 * k + sd, l, r, rs);
      for (int cam = 0; cam < 2; ++cam) {
        const Detections d = det.detect(cam == 0 ? l : r);
        const CameraIntrinsics& ci = cam == 0 ? s.rig.left : s.rig.right;
        for (const auto& t : s.targets(p)) {
          const TargetView v = viewOf(s, t, p, cam);
          const Eigen::Vector3d &X = v.X, &nn3 = v.normal;
          const Vec2& ell = v.ellipse_px;
          if (sd == 0) {  // what the renderer paints: the circle through its local homography
            Eigen::Isometry3d cT = Eigen::Isometry3d::Identity();
            cT.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), nn3).toRotationMatrix();
            cT.translation() = X;
            Eigen::Matrix3d H;
            if (targetHomography(ci, facingCamera(cT), rho, H)) {  // the dot's own homography (render_view.cpp)
              const Eigen::Matrix3d C = H.inverse().transpose() * Eigen::Vector3d(1, 1, -rho * rho).asDiagonal() * H.inverse();
              const Eigen::Vector3d c = C.inverse() * Eigen::Vector3d(0, 0, 1);
              const Eigen::Vector3d h0 = H * Eigen::Vector3d(0, 0, 1);
              s_hell += (c.head<2>() / c.z() - ell).squaredNorm();
              s_hc += (h0.head<2>() / h0.z() - projectPoint(ci, X)).squaredNorm();
              ++nh;
            }
          }
          for (const auto& dd : d)
            if (dd.id == t.id) err[cam][t.id].push_back(dd.ellipse_centre - ell);
        }
      }
    }
    for (int cam = 0; cam < 2; ++cam)
      for (const auto& [id, v] : err[cam]) {
        Vec2 m = Vec2::Zero();
        for (const auto& e : v) m += e;
        m /= v.size();
        s_bias += m.squaredNorm();
        worst = std::max(worst, m.norm());
        ++nb;
        for (const auto& e : v) { s_noise += (e - m).squaredNorm(); ++nn; }
        if (k == 0) std::printf("  pose %d cam %d id %2d: bias (%+.4f, %+.4f) px over %zu renders\n", k, cam, id, m.x(), m.y(), v.size());
      }
  }
  std::printf("ellipse centre vs theoretical ellipse centre: bias RMS per axis %.4f px (worst %.4f), noise RMS per axis %.4f px\n",
              std::sqrt(s_bias / (2 * nb)), worst, std::sqrt(s_noise / (2 * nn)));
  std::printf("renderer's homography vs the camera model: ellipse centre RMS per axis %.4f px, circle centre %.4f px\n",
              std::sqrt(s_hell / (2 * nh)), std::sqrt(s_hc / (2 * nh)));
}

TEST_CASE("rendered reference rig: detector centre errors", "[.diag]") {
  const ReferenceScene s = makeReferenceScene("reference_layout.yaml");
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (const bool correct : {true, false}) {
    targets::DetectorOptions o;
    o.bits = s.layout.bits;
    o.polarity = targets::Polarity::Light;
    o.correct_perspective = correct;
    targets::RingTargetDetector det(o);
    double s_truth = 0, s_ell = 0, s_off = 0;
    int n = 0;
    for (int k = 0; k < 8; ++k) {
      Pose p = s.home;
      if (k > 0) {
        p.t += Eigen::Vector3d(30 * u(rng), 30 * u(rng), 30 * u(rng));
        p.angles += Eigen::Vector3d(u(rng), u(rng), u(rng)) * (5 * M_PI / 180);
      }
      cv::Mat l, r;
      renderPair(s, p, {}, 100 + k, l, r);
      for (int cam = 0; cam < 2; ++cam) {
        const Detections d = det.detect(cam == 0 ? l : r);
        for (const auto& t : s.targets(p)) {
          const TargetView v = viewOf(s, t, p, cam);
          const Vec2 &truth = v.centre_px, &ell = v.ellipse_px;
          for (const auto& dd : d)
            if (dd.id == t.id) {
              s_truth += (dd.centre - truth).squaredNorm();
              s_ell += (dd.centre - ell).squaredNorm();
              s_off += (ell - truth).squaredNorm();
              ++n;
            }
        }
      }
    }
    std::printf("correct_perspective %d: %d detections; RMS per axis vs truth %.4f px, vs ellipse centre %.4f px; "
                "perspective offset RMS %.4f px\n",
                correct, n, std::sqrt(s_truth / (2 * n)), std::sqrt(s_ell / (2 * n)), std::sqrt(s_off / (2 * n)));
  }
}

// The eccentricity correction alone: detections at the true imaged ellipse centres (with their
// eccentricity) plus Gaussian noise, marked has_ellipse, through the accuracy procedure.
TEST_CASE("reference rig: projected ellipse centres through the eccentricity correction", "[.diag]") {
  const ReferenceScene s = makeReferenceScene("reference_layout.yaml");
  for (const double sigma : {0.0, 0.004}) {
    for (const bool correct : {true, false}) {
      const DetectionSource src = exactEllipseCentres(sigma, correct);
      const AccuracyFigures f = runAccuracy(s, src, 5, 60, 1, 2);
      std::printf("sigma %.3f px, eccentricity %s: ASME %.2f um, pose %.2f um / %.5f deg, hidden %.2f um / %.5f deg, "
                  "pred %.2f um / %.5f deg\n",
                  sigma, correct ? "corrected" : "left in", f.single_point_um, f.pos_rms_um, f.ori_rms_deg,
                  f.pos_rms_hidden_um, f.ori_rms_hidden_deg, f.pos_pred_um, f.ori_pred_deg);
    }
  }
}

// Where the sim placement's constant offset comes from: survey and bb_T_ee on exact centres
// (with their eccentricity, has_ellipse), the rest rendered.
TEST_CASE("rendered with the simulator's camera placement: survey on exact centres", "[.diag]") {
  const ReferenceScene s = simPlacementScene();
  const DetectionSource rendered = renderedDetections();
  const DetectionSource exact = exactEllipseCentres(0.0, true);
  auto calls = std::make_shared<int>(0);
  const DetectionSource mixed = [rendered, exact, calls](const ReferenceScene& sc, const Pose& platform,
                                                  const std::set<int>& hidden, std::mt19937& rng, Detections& left,
                                                  Detections& right) {
    if ((*calls)++ >= 50) return rendered(sc, platform, hidden, rng, left, right);
    exact(sc, platform, hidden, rng, left, right);
  };
  const AccuracyFigures f = runAccuracy(s, mixed, 5, 30, 1, 2);
  std::printf("sim placement, survey exact: pose %.2f um / %.5f deg, hidden %.2f um / %.5f deg, failures %d\n",
              f.pos_rms_um, f.ori_rms_deg, f.pos_rms_hidden_um, f.ori_rms_hidden_deg, f.failures);
}

// The surveyed model (cluster geometry, bb_T_ee) from rendered images at home against the one from exact centres.
TEST_CASE("rendered: survey and bb_T_ee against the exact ones", "[.diag]") {
  const ReferenceScene s = diagScene();
  std::mt19937 rng(5);
  const PoseMeasurementModel a = surveyedModel(s, renderedDetections(), rng), b = surveyedModel(s, exactEllipseCentres(0.0, true), rng);
  auto dump = [](const char* name, const ClusterSurvey& x, const ClusterSurvey& y) {
    for (std::size_t k = 0; k < x.def.ids.size(); ++k)
      std::printf("  %s id %d: survey difference (%+.2f %+.2f %+.2f) um\n", name, x.def.ids[k], 1e3 * (x.local[k] - y.local[k]).x(),
                  1e3 * (x.local[k] - y.local[k]).y(), 1e3 * (x.local[k] - y.local[k]).z());
  };
  dump("bb", a.bb, b.bb);
  dump("aa", a.aa, b.aa);
  dump("ee", a.ee, b.ee);
  const Eigen::Isometry3d d = b.bb_T_ee.T.inverse() * a.bb_T_ee.T;
  const Eigen::Vector3d t = a.bb_T_ee.T.translation() - b.bb_T_ee.T.translation();
  std::printf("bb_T_ee: translation difference (%+.2f %+.2f %+.2f) um, rotation %.5f deg\n", 1e3 * t.x(), 1e3 * t.y(),
              1e3 * t.z(), Eigen::AngleAxisd(d.linear()).angle() * 180 / M_PI);
}

// The ASME target (15) at home: scatter of its centres and of its triangulated point, and how often the
// grey-level dot fit fell back to the edge-point ellipse.
TEST_CASE("rendered reference rig: the ASME target at home", "[.diag]") {
  const ReferenceScene s = diagScene();
  targets::DetectorOptions o;
  o.bits = s.layout.bits;
  o.polarity = targets::Polarity::Light;
  targets::RingTargetDetector det(o);
  std::vector<Vec2> cl, cr;
  std::vector<Eigen::Vector3d> X;
  int fallbacks = 0;
  EccentricityWork work;
  std::vector<TriangulatedPoint> pts;
  for (int k = 0; k < 60; ++k) {
    cv::Mat l, r;
    renderPair(s, s.home, {}, 7000 + k, l, r);
    const Detections dl = det.detect(l);
    fallbacks += det.rejects().dot_fit_fallbacks;
    const Detections dr = det.detect(r);
    fallbacks += det.rejects().dot_fit_fallbacks;
    for (const auto& d : dl) if (d.id == 15) cl.push_back(d.ellipse_centre);
    for (const auto& d : dr) if (d.id == 15) cr.push_back(d.ellipse_centre);
    triangulateTargets(s.rig, s.layout, dl, dr, {}, work, pts);
    for (const auto& p : pts) if (p.id == 15 && p.ok()) X.push_back(p.X);
  }
  auto spread2 = [](const std::vector<Vec2>& v) {
    Vec2 m = Vec2::Zero(); for (const auto& e : v) m += e; m /= v.size();
    Vec2 s2 = Vec2::Zero(); for (const auto& e : v) s2 += (e - m).cwiseAbs2();
    return Vec2((s2 / v.size()).cwiseSqrt());
  };
  Eigen::Vector3d m = Eigen::Vector3d::Zero(); for (const auto& e : X) m += e; m /= X.size();
  Eigen::Vector3d s2 = Eigen::Vector3d::Zero(); double worst = 0;
  for (const auto& e : X) { s2 += (e - m).cwiseAbs2(); worst = std::max(worst, (e - m).norm()); }
  const Vec2 sl = spread2(cl), sr = spread2(cr);
  std::printf("target 15 at home: centre std left (%.4f, %.4f) right (%.4f, %.4f) px; point std (%.1f, %.1f, %.1f) um, "
              "largest deviation %.1f um over %zu; dot-fit fallbacks %d\n",
              sl.x(), sl.y(), sr.x(), sr.y(), 1e3 * std::sqrt(s2.x() / X.size()), 1e3 * std::sqrt(s2.y() / X.size()),
              1e3 * std::sqrt(s2.z() / X.size()), 1e3 * worst, X.size(), fallbacks);
}
