// Acceptance item 2 of [V2] (geometric pipeline): single-point accuracy (ASME
// B89.4.22) and pose error against ground truth through triangulation →
// clusters → frames → pose (Eq. 15–19) on the reference rig, with projected
// true centres perturbed by Gaussian centre noise σ. The image-based variant
// swaps projectedCentres() for a render + detect DetectionSource.
#include "accuracy_procedure.hpp"

#include <catch2/catch.hpp>

#include <cstdio>

using namespace stewart;
using namespace stewart::vision;
using namespace stewart::vision::test;

TEST_CASE("write config/cameras/reference_stereo.yaml from its construction", "[.generate-config]") {
  const StereoRig rig = referenceRigByConstruction();
  REQUIRE(writeStereoRig(std::string(STEWART_SOURCE_DIR) + "/config/cameras/reference_stereo.yaml", rig).empty());
}

TEST_CASE("reference rig: the config file is the documented construction", "[stereo][scene]") {
  Eigen::Isometry3d B_T_cam;
  const StereoRig c = referenceRigByConstruction(&B_T_cam);
  const ReferenceScene s = makeReferenceScene("reference_layout.yaml");
  CHECK((s.rig.R - c.R).norm() < 1e-12);
  CHECK((s.rig.T - c.T).norm() < 1e-9);
  CHECK(s.rig.left.fx == c.left.fx);
  CHECK(s.rig.baseline() == Approx(800.0));
  CHECK(s.rig.left.width == 2048);
  CHECK(s.rig.left.height == 1536);
  // Platform ≈ 1.5 m from the cameras.
  const Eigen::Vector3d P = (s.B_T_cam.inverse() * Eigen::Vector3d(0, 0, 520));
  CHECK(P.norm() > 1450);
  CHECK(P.norm() < 1650);
}

TEST_CASE("reference scene: every target inside both images over the pose range", "[stereo][scene]") {
  for (const char* layout : {"reference_layout.yaml", "paper_layout.yaml"}) {
    const ReferenceScene s = makeReferenceScene(layout);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-1, 1);
    for (int k = 0; k < 50; ++k) {
      Pose p = s.home;
      p.t += Eigen::Vector3d(30 * u(rng), 30 * u(rng), 30 * u(rng));
      p.angles += Eigen::Vector3d(u(rng), u(rng), u(rng)) * deg2rad(5.0);
      for (const auto& t : s.targets(p)) {
        const Vec2 l = projectPoint(s.rig.left, t.X), r = projectPoint(s.rig.right, s.rig.R * t.X + s.rig.T);
        INFO(layout << " target " << t.id << " at " << l.transpose() << " / " << r.transpose());
        CHECK(l.x() > 20);
        CHECK(l.x() < 2028);
        CHECK(l.y() > 20);
        CHECK(l.y() < 1516);
        CHECK(r.x() > 20);
        CHECK(r.x() < 2028);
        CHECK(r.y() > 20);
        CHECK(r.y() < 1516);
      }
    }
  }
}

TEST_CASE("noise-free chain reproduces the true pose", "[stereo][accuracy]") {
  const ReferenceScene s = makeReferenceScene("reference_layout.yaml");
  const AccuracyFigures f = runAccuracy(s, projectedCentres(0.0), 1, 20);
  CHECK(f.failures == 0);
  CHECK(f.single_point_um < 1e-6);
  CHECK(f.pos_rms_um < 1e-3);
  CHECK(f.ori_rms_deg < 1e-7);
  CHECK(f.pos_rms_hidden_um < 1e-3);
}

TEST_CASE("accuracy table as a function of the centre noise (report)", "[stereo][accuracy][.table]") {
  std::printf("%-10s %4s %8s | %10s %6s | %10s %10s | %10s %10s | %10s %10s\n", "layout", "win", "sigma px", "ASME um", "max",
              "pos um", "ori deg", "pos-1 um", "ori-1 deg", "pred um", "pred deg");
  for (const char* layout : {"reference_layout.yaml", "paper_layout.yaml"}) {
    const ReferenceScene s = makeReferenceScene(layout);
    for (int window : {1, 25})
      for (double sigma : {0.005, 0.01, 0.02, 0.03, 0.05}) {
        const AccuracyFigures f = runAccuracy(s, projectedCentres(sigma), 11, 500, window);
        std::printf("%-10s %4d %8.3f | %10.2f %6.2f | %10.2f %10.5f | %10.2f %10.5f | %10.2f %10.5f  (failures %d)\n",
                    s.layout.name.c_str(), window, sigma, f.single_point_um, f.single_point_max_um, f.pos_rms_um, f.ori_rms_deg,
                    f.pos_rms_hidden_um, f.ori_rms_hidden_deg, f.pos_pred_um, f.ori_pred_deg, f.failures);
      }
  }
}

TEST_CASE("acceptance 2 (projected centres, sigma 0.005 px): ASME <= 30 um, pose <= 15 um / 0.004 deg", "[stereo][accuracy]") {
  // σ = 0.005 px: the measured scatter of an efficient centre estimator on the
  // rendered reference dot (test_centre_noise.cpp: 0.0041 px), rounded up.
  const ReferenceScene s = makeReferenceScene("reference_layout.yaml");
  const AccuracyFigures f = runAccuracy(s, projectedCentres(0.005), 23, 300);
  std::printf("reference layout, sigma 0.005 px: ASME %.2f um (max of 20: %.2f), pose %.2f um / %.5f deg, "
              "one {aa} target hidden %.2f um / %.5f deg\n",
              f.single_point_um, f.single_point_max_um, f.pos_rms_um, f.ori_rms_deg, f.pos_rms_hidden_um,
              f.ori_rms_hidden_deg);
  CHECK(f.failures == 0);
  CHECK(f.single_point_um <= 30.0);  // mean of 20 procedures; the largest is reported
  CHECK(f.pos_rms_um <= 15.0);
  CHECK(f.ori_rms_deg <= 0.004);
  CHECK(f.pos_rms_hidden_um <= 30.0);
  CHECK(f.ori_rms_hidden_deg <= 0.01);
  // The pose covariances describe the errors (within 25 %).
  CHECK(f.pos_rms_um == Approx(f.pos_pred_um).epsilon(0.25));
  CHECK(f.ori_rms_deg == Approx(f.ori_pred_deg).epsilon(0.25));
}
