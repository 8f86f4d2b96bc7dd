// bench_bb_t_ee: how good bb_T_ee (Eq. 15) gets with the number of frames averaged ([E2]).
// stewart-sim's renderer (config/rig.yaml's scene, platform removed as in the survey) renders
// F frames of {bb} and {ee}; the daemon's unit (vision/stereo/stereo_pose) triangulates them and
// measureBbTee averages the first N. Printed per N: the error against the scene's true bb_T_ee
// (translation µm, rotation µrad) over S noise seeds — RMS and the RMS of error/σ (σ: the
// covariance measureBbTee reports) — so a reader sees whether more frames help (noise) or the
// error stays (the detector's fixed centre bias at this view, which frame averaging cannot remove).
//   build/bin/bench_bb_t_ee [--frames 400] [--seeds 4] [--config config/rig.yaml] [--noise GREY] [--oversample K]
//                           [--write-truth FILE] [--write-mean FILE]
// --noise / --oversample override the scene's sensor noise and optical oversampling (0 noise: the
// systematic part alone); --write-truth writes the scene's true bb_T_ee as a bb_T_ee file, --write-mean the
// estimate from all F frames of the first seed.
#include "common/atomic_file.hpp"
#include "kinematics/geometry_yaml.hpp"
#include "sim/simulator.hpp"
#include "vision/stereo/camera_model.hpp"
#include "vision/stereo/stereo_pose.hpp"
#include "vision/stereo/target_layout.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  using namespace stewart;
  int frames = 400, seeds = 4;
  std::string config = std::string(STEWART_SOURCE_DIR) + "/config/rig.yaml", write_truth, write_mean;
  double noise = -1;
  int oversample = -1;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--frames") && i + 1 < argc) frames = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--seeds") && i + 1 < argc) seeds = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--config") && i + 1 < argc) config = argv[++i];
    else if (!std::strcmp(argv[i], "--noise") && i + 1 < argc) noise = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--oversample") && i + 1 < argc) oversample = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--write-truth") && i + 1 < argc) write_truth = argv[++i];
    else if (!std::strcmp(argv[i], "--write-mean") && i + 1 < argc) write_mean = argv[++i];
    else {
      std::fprintf(stderr, "usage: bench_bb_t_ee [--frames F] [--seeds S] [--config rig.yaml] [--noise GREY] "
                   "[--oversample K] [--write-truth FILE] [--write-mean FILE]\n");
      return 2;
    }
  }
  sim::SimConfig cfg = sim::loadSimConfig(config);
  if (noise >= 0) cfg.render.noise_sigma = noise;
  if (oversample >= 0) cfg.render.optical_oversample = oversample;
  const Geometry nominal = loadGeometry(cfg.files.platform);
  const vision::StereoRig rig = vision::readStereoRig(cfg.files.stereo_calibration);
  const vision::TargetLayout layout = vision::loadTargetLayout(cfg.files.target_layout);
  vision::StereoPoseOptions po;
  po.bb_T_ee_frames = 0;  // the unit only triangulates; the averaging is done here for every N
  const vision::StereoPoseModel model = vision::makeStereoPoseModel(rig, layout, po);

  std::vector<int> ns;
  for (int n : {5, 10, 20, 50, 100, 200, 400, 1000, 2000})
    if (n <= frames) ns.push_back(n);
  struct Acc {
    double t2 = 0, r2 = 0, zt2 = 0, zr2 = 0, sig_t = 0, sig_r = 0;
    int n = 0;
  };
  std::vector<Acc> acc(ns.size());
  std::printf("bench_bb_t_ee: %s, %d frames of {bb} and {ee} (platform removed), %d noise seeds, noise %.2f grey, "
              "optical oversample %d\n", config.c_str(), frames, seeds, cfg.render.noise_sigma, cfg.render.optical_oversample);
  for (int seed = 0; seed < seeds; ++seed) {
    sim::Scene scene = sim::makeScene(cfg.files, cfg.scene, &nominal);
    sim::StereoRenderer renderer(scene, cfg.render);
    const Eigen::Isometry3d truth = scene.cam_T_bb().inverse() * scene.cam_T_ee();
    if (seed == 0 && !write_truth.empty()) {
      vision::BbTee t;
      t.ok = true;
      t.T = truth;
      t.frames = 0;
      const std::string err = writeFileAtomically(write_truth, vision::bbTeeToYaml(t));
      if (!err.empty()) {
        std::fprintf(stderr, "bench_bb_t_ee: %s\n", err.c_str());
        return 1;
      }
    }
    vision::StereoPoseData data(model);
    std::vector<std::vector<vision::TriangulatedPoint>> seen;
    cv::Mat l, r;
    for (int k = 0; k < frames; ++k) {
      renderer.render(nominal.home, 100000u * static_cast<std::uint64_t>(seed + 1) + static_cast<std::uint64_t>(k), l,
                      r, nullptr, nullptr, false);
      vision::measureStereoPose(model, data, l, r);
      seen.push_back(data.pose.points);
    }
    if (seed == 0 && !write_mean.empty()) {
      const vision::BbTee all = vision::measureBbTee(model.pose.bb, model.pose.ee, seen, model.pose.registration);
      const std::string err = all.ok ? writeFileAtomically(write_mean, vision::bbTeeToYaml(all)) : all.reason;
      if (!err.empty()) {
        std::fprintf(stderr, "bench_bb_t_ee: %s\n", err.c_str());
        return 1;
      }
    }
    for (std::size_t i = 0; i < ns.size(); ++i) {
      // Disjoint blocks of N frames: each an independent estimate of the same bb_T_ee.
      for (int b = 0; (b + 1) * ns[i] <= frames; ++b) {
        const std::vector<std::vector<vision::TriangulatedPoint>> block(seen.begin() + b * ns[i],
                                                                        seen.begin() + (b + 1) * ns[i]);
        const vision::BbTee e = vision::measureBbTee(model.pose.bb, model.pose.ee, block, model.pose.registration);
        if (!e.ok) {
          std::fprintf(stderr, "bench_bb_t_ee: seed %d, N %d: %s\n", seed, ns[i], e.reason.c_str());
          return 1;
        }
        // Left perturbation in {bb} (the covariance's convention): T = exp(ξ)·truth.
        const Eigen::Isometry3d d = e.T * truth.inverse();
        const Eigen::Vector3d rho = d.translation();
        const Eigen::AngleAxisd aa(d.linear());
        const Eigen::Vector3d phi = aa.angle() * aa.axis();
        Acc& a = acc[i];
        a.t2 += rho.squaredNorm();
        a.r2 += phi.squaredNorm();
        const Eigen::Matrix3d Ct = e.covariance.topLeftCorner<3, 3>(), Cr = e.covariance.bottomRightCorner<3, 3>();
        a.zt2 += rho.dot(Ct.ldlt().solve(rho)) / 3.0;
        a.zr2 += phi.dot(Cr.ldlt().solve(phi)) / 3.0;
        a.sig_t += std::sqrt(Ct.trace());
        a.sig_r += std::sqrt(Cr.trace());
        ++a.n;
      }
    }
  }
  std::printf("  %5s %7s %12s %12s %12s %12s %10s %10s\n", "N", "blocks", "|dt| RMS um", "sigma_t um", "|dphi| urad",
              "sigma_r urad", "z_t RMS", "z_r RMS");
  for (std::size_t i = 0; i < ns.size(); ++i) {
    const Acc& a = acc[i];
    if (!a.n) continue;
    std::printf("  %5d %7d %12.3f %12.3f %12.3f %12.3f %10.2f %10.2f\n", ns[i], a.n, 1e3 * std::sqrt(a.t2 / a.n),
                1e3 * a.sig_t / a.n, 1e6 * std::sqrt(a.r2 / a.n), 1e6 * a.sig_r / a.n, std::sqrt(a.zt2 / a.n),
                std::sqrt(a.zr2 / a.n));
  }
  return 0;
}
