#include "accuracy_procedure.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace stewart::vision::test {

PoseMeasurementModel surveyedModel(const ReferenceScene& scene, const DetectionSource& source, std::mt19937& rng,
                                   int frames) {
  PoseMeasurementModel m;
  m.rig = scene.rig;
  m.layout = scene.layout;
  std::vector<std::vector<TriangulatedPoint>> tri(static_cast<std::size_t>(frames));
  Detections l, r;
  EccentricityWork work;
  for (auto& f : tri) {
    source(scene, scene.home, {}, rng, l, r);
    triangulateTargets(scene.rig, scene.layout, l, r, m.triangulation, work, f);
  }
  const SurveyResult bb = surveyCluster(scene.layout.bb, tri), aa = surveyCluster(scene.layout.aa, tri),
                     ee = surveyCluster(scene.layout.ee, tri);
  if (!bb.ok || !aa.ok || !ee.ok) throw std::runtime_error("survey failed: " + bb.reason + aa.reason + ee.reason);
  m.bb = bb.survey;
  m.aa = aa.survey;
  m.ee = ee.survey;
  m.bb_T_ee = measureBbTee(m.bb, m.ee, tri, m.registration);
  if (!m.bb_T_ee.ok) throw std::runtime_error(m.bb_T_ee.reason);
  return m;
}

AccuracyFigures runAccuracy(const ReferenceScene& scene, const DetectionSource& source, unsigned seed, int poses,
                            int reference_window, int procedures) {
  std::mt19937 rng(seed);
  AccuracyFigures f;
  PoseMeasurementModel m = surveyedModel(scene, source, rng);
  m.reference_window = reference_window;
  PoseMeasurementData data;
  Detections l, r;
  for (int k = 1; k < reference_window; ++k) {  // warm-up of the reference window
    source(scene, scene.home, {}, rng, l, r);
    measurePose(m, data, l, r);
  }

  // Single point (ASME B89.4.22): 30 repeated measurements of target 15 at home,
  // the whole procedure repeated 20 times.
  for (int k = 0; k < procedures; ++k) {
    std::vector<std::vector<TriangulatedPoint>> frames(kAsmeSinglePointMeasurements);
    for (auto& fr : frames) {
      source(scene, scene.home, {}, rng, l, r);
      triangulateTargets(scene.rig, scene.layout, l, r, m.triangulation, data.eccentricity, fr);
    }
    const double a = singlePointAccuracy(targetSeries(frames, scene.layout.aa.ids[0])).max_deviation_mm * 1e3;
    f.single_point_um += a / procedures;
    f.single_point_max_um = std::max(f.single_point_max_um, a);
  }

  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> pick(0, static_cast<int>(scene.layout.aa.ids.size()) - 1);
  double sp = 0, so = 0, sph = 0, soh = 0, pp = 0, po = 0;
  for (int k = 0; k < poses; ++k) {
    Pose truth = scene.home;
    truth.t += Eigen::Vector3d(30 * u(rng), 30 * u(rng), 30 * u(rng));
    truth.angles += Eigen::Vector3d(u(rng), u(rng), u(rng)) * deg2rad(5.0);
    for (int hidden = 0; hidden < 2; ++hidden) {
      std::set<int> hide;
      if (hidden) hide.insert(scene.layout.aa.ids[static_cast<std::size_t>(pick(rng))]);
      source(scene, truth, hide, rng, l, r);
      const PoseMeasurement pm = measurePose(m, data, l, r);
      if (!pm.ok()) {
        if (std::getenv("STEWART_ACCURACY_VERBOSE"))
          std::printf("pose %3d%s: %s (aa %s, %d/%d; ee %s), %zu+%zu detections\n", k, hidden ? " (one hidden)" : "",
                      toString(pm.status), toString(pm.aa.status), pm.aa.used, pm.aa.visible, toString(pm.ee.status),
                      l.size(), r.size());
        ++f.failures;
        continue;
      }
      const PoseError e = poseError(pm.pose, truth);
      if (std::getenv("STEWART_ACCURACY_VERBOSE"))
        std::printf("pose %3d%s: dP %7.2f um (%+6.1f %+6.1f %+6.1f) dPhi %.5f deg  aa %d/%zu ee %d/%zu, %zu+%zu detections\n", k,
                    hidden ? " (one hidden)" : "", e.dP * 1e3, (pm.pose.t - truth.t).x() * 1e3, (pm.pose.t - truth.t).y() * 1e3,
                    (pm.pose.t - truth.t).z() * 1e3, rad2deg(e.dPhi), pm.aa.used, scene.layout.aa.ids.size(),
                    pm.ee.used, scene.layout.ee.ids.size(), l.size(), r.size());
      (hidden ? sph : sp) += e.dP * e.dP;
      (hidden ? soh : so) += e.dPhi * e.dPhi;
      if (!hidden) {
        pp += pm.covariance.topLeftCorner<3, 3>().trace();
        po += pm.covariance.bottomRightCorner<3, 3>().trace();
      }
    }
  }
  f.poses = poses;
  f.pos_rms_um = std::sqrt(sp / poses) * 1e3;
  f.ori_rms_deg = rad2deg(std::sqrt(so / poses));
  f.pos_rms_hidden_um = std::sqrt(sph / poses) * 1e3;
  f.ori_rms_hidden_deg = rad2deg(std::sqrt(soh / poses));
  f.pos_pred_um = std::sqrt(pp / poses) * 1e3;
  f.ori_pred_deg = rad2deg(std::sqrt(po / poses));
  return f;
}

}  // namespace stewart::vision::test
