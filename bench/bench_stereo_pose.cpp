// Benchmark of [V2] acceptance item 4: triangulation + clusters + frames + pose
// (Eq. 15–19) for the 12 targets of the reference layout, one stereo pair per
// call, on one core. Also counts heap allocations per call after warm-up
// (the real-time rule: none).
#include "allocation_count.hpp"
#include "reference_scene.hpp"

#include "vision/stereo/pose_measurement.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>

using namespace stewart;
using namespace stewart::vision;
using namespace stewart::vision::test;

int main(int argc, char** argv) {
  const int iterations = argc > 1 ? std::atoi(argv[1]) : 20000;
  const ReferenceScene s = makeReferenceScene("reference_layout.yaml");
  BbTee bb_T_ee;  // as the survey would find it: the true relative pose (Eq. 15)
  bb_T_ee.ok = true;
  bb_T_ee.T = s.cam_T_bb().inverse() * s.cam_T_ee();
  PoseMeasurementModel m = nominalPoseModel(s.rig, s.layout, bb_T_ee);
  // 64 different noisy pairs of the 12 targets, prepared before timing.
  std::mt19937 rng(1);
  std::vector<std::pair<Detections, Detections>> pairs(64);
  std::uniform_real_distribution<double> u(-1, 1);
  for (auto& pr : pairs) {
    Pose p = s.home;
    p.t += Eigen::Vector3d(30 * u(rng), 30 * u(rng), 30 * u(rng));
    p.angles += Eigen::Vector3d(u(rng), u(rng), u(rng)) * deg2rad(5.0);
    projectedCentres(0.02)(s, p, {}, rng, pr.first, pr.second);
    // As the ring-target detector delivers them: with the dot's ellipse, so that the
    // eccentricity correction (second triangulation) is part of what is timed.
    for (Detections* ds : {&pr.first, &pr.second})
      for (TargetDetection& d : *ds) {
        d.has_ellipse = true;
        d.ellipse_centre = d.centre;
        d.ellipse_covariance = d.covariance;
      }
  }
  PoseMeasurementData data;
  std::printf("bench_stereo_pose: %zu targets per pair, %d iterations\n", pairs[0].first.size(), iterations);
  for (const bool window : {false, true}) {
    m.reference_window = window ? 25 : 1;
    for (int k = 0; k < 200; ++k) measurePose(m, data, pairs[k % 64].first, pairs[k % 64].second);  // warm-up
    std::vector<double> us;
    us.reserve(static_cast<std::size_t>(iterations));
    int failures = 0;
    const long a0 = allocationCount();
    for (int k = 0; k < iterations; ++k) {
      const auto& pr = pairs[static_cast<std::size_t>(k % 64)];
      const auto t0 = std::chrono::steady_clock::now();
      const PoseMeasurement pm = measurePose(m, data, pr.first, pr.second);
      const auto t1 = std::chrono::steady_clock::now();
      failures += !pm.ok();
      us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    }
    const long allocs = allocationCount() - a0 - 0;  // us was reserved: no allocation from the timing itself
    std::sort(us.begin(), us.end());
    double mean = 0;
    for (double x : us) mean += x;
    mean /= static_cast<double>(us.size());
    std::printf("  reference window %2d: mean %.1f us, median %.1f us, p99 %.1f us, max %.1f us; "
                "heap allocations per call %.3f; failures %d\n",
                m.reference_window, mean, us[us.size() / 2], us[us.size() * 99 / 100], us.back(),
                static_cast<double>(allocs) / iterations, failures);
  }
  return 0;
}
