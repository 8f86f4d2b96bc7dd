// Benchmarks of kinematics/ (not tests): FK solve and a complete 72-pose
// identification on one core. Goals ([K1]): FK ≤ 5 µs, identification ≤ 10 ms.
// Usage: build/bin/bench_kinematics [--quick]
#include "kinematics/geometry_yaml.hpp"
#include "kinematics/simulation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

using namespace stewart;
using Clock = std::chrono::steady_clock;

namespace {

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(p * (v.size() - 1))];
}

}  // namespace

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
  const Geometry g = loadGeometry(STEWART_CONFIG_DIR "/platforms/reference.yaml");
  PoseSetSpec spec;
  std::mt19937_64 rng(1);
  const auto poses = randomWorkspacePoses(g, spec, quick ? 1000 : 20000, rng);
  std::vector<LegVector> random_q;
  for (const Pose& p : poses) random_q.push_back(inverseKinematics(g, p).q);

  // A smooth 1 kHz trajectory, for FK seeded with the previous solution (tracking).
  std::vector<LegVector> traj;
  for (int k = 0; k < (quick ? 1000 : 20000); ++k) {
    const double s = k * 1e-3;
    const Pose p{g.home.t + Vec3(40 * std::sin(0.7 * s), 40 * std::cos(0.5 * s), 25 * std::sin(1.1 * s)),
                 Vec3(0.15 * std::sin(0.9 * s), 0.15 * std::cos(0.6 * s), 0.15 * std::sin(0.4 * s))};
    traj.push_back(inverseKinematics(g, p).q);
  }

  // FK from home (the worst seed) on random poses, then tracking along the trajectory.
  FkWorkspace ws;
  for (int pass = 0; pass < 2; ++pass) {
    const std::vector<LegVector>& q = pass == 0 ? random_q : traj;
    std::vector<double> us;
    int iters = 0;
    Pose seed = g.home;
    const auto t0 = Clock::now();
    for (std::size_t k = 0; k < q.size(); ++k) {
      const auto a = Clock::now();
      const FkResult r = forwardKinematics(g, q[k], pass == 0 ? g.home : seed, ws);
      us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - a).count());
      iters += r.iterations;
      if (pass == 1) seed = r.pose;
    }
    const double total = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
    std::printf("FK %-28s n=%zu  mean %.2f us  p50 %.2f us  p99 %.2f us  (%.2f iterations avg)\n",
                pass == 0 ? "random poses, from home:" : "1 kHz trajectory, tracking:", q.size(), total / q.size(),
                percentile(us, 0.5), percentile(us, 0.99), double(iters) / q.size());
  }

  // Identification: 72 poses, noise-free and with the paper's noise level.
  for (const double noise : {0.0, 0.015}) {
    SimulationOptions o;
    o.noise_mm = noise;
    o.noise_rad = deg2rad(noise / 3.0);
    o.validation = 0;
    const SimulationReport rep = simulateIdentification(g, o);
    std::vector<Sample> samples;
    std::mt19937_64 nr(7);
    std::normal_distribution<double> n(0, 1);
    for (const Pose& X : rep.pose_set.poses) {
      Sample s;
      s.q = inverseKinematics(g, X).q;
      s.measured = forwardKinematics(rep.truth, s.q, X).pose;
      for (int k = 0; k < 3; ++k) s.measured.t[k] += noise * n(nr);
      samples.push_back(s);
    }
    IdentificationWorkspace iws;
    std::vector<double> ms;
    int iterations = 0;
    for (int rep_i = 0; rep_i < (quick ? 5 : 50); ++rep_i) {
      const auto a = Clock::now();
      const IdentificationSummary s = identify(g, samples, {}, iws);
      ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - a).count());
      iterations = s.iterations;
    }
    std::printf("identification, 72 poses, noise %.3f mm: p50 %.2f ms  min %.2f ms  max %.2f ms  (%d iterations)\n",
                noise, percentile(ms, 0.5), percentile(ms, 0.0), percentile(ms, 1.0), iterations);
  }
  return 0;
}
