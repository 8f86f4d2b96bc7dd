// stewart fk: pose from actuator readings (Newton–Raphson on Eq. 1).
#include "common.hpp"

#include "kinematics/forward_kinematics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>

namespace stewart::cli {

namespace {

/// Without a home pose (or --seed): {A} level above {B}, at the height where the legs have their mean
/// length S_i + q_i — the same side of the base as every real platform.
Pose seedAboveBase(const Geometry& g, const LegVector& q) {
  double z = 0;
  for (int i = 0; i < kLegs; ++i) {
    const double len = g.S[static_cast<std::size_t>(i)] + q[i];
    const double horizontal = (g.A[static_cast<std::size_t>(i)] - g.B[static_cast<std::size_t>(i)]).head<2>().norm();
    const double vertical = std::sqrt(std::max(len * len - horizontal * horizontal, 1.0));
    z += (vertical + g.B[static_cast<std::size_t>(i)].z() - g.A[static_cast<std::size_t>(i)].z()) / kLegs;
  }
  Pose p;
  p.t = Vec3(0, 0, z);
  return p;
}

}  // namespace

void registerFk(CLI::App& app) {
  struct Opts {
    std::string platform;
    std::vector<double> q, seed;
    bool json = false;
    int max_iterations = 30;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* c = app.add_subcommand("fk", "Forward kinematics: pose of {A} in {B} from the actuator readings q");
  addPlatformOption(*c, o->platform);
  c->add_option("--q", o->q, "Q1 … Q6: actuator readings (mm); leg length = S_i + q_i")->expected(6)->required();
  c->add_option("--seed", o->seed, "X Y Z ALPHA BETA GAMMA (mm, deg): start pose (default home)")->expected(6);
  c->add_option("--max-iterations", o->max_iterations, "Newton-Raphson iteration limit")->capture_default_str();
  c->add_flag("--json", o->json, "Print JSON");
  c->callback([o] {
    const Geometry g = loadPlatform(o->platform);
    LegVector q;
    for (int i = 0; i < kLegs; ++i) q[i] = o->q[i];
    if (!q.allFinite()) throw Exit{exit_code::kBadInput, "--q: values must be finite numbers"};
    // Stroke: q outside [q_min, q_max] is no pose the platform can reach; said, not refused (a reading
    // may be slightly beyond a conservative limit).
    for (int i = 0; i < kLegs; ++i)
      if ((g.limits.q_min && q[i] < *g.limits.q_min) || (g.limits.q_max && q[i] > *g.limits.q_max))
        std::cerr << "stewart: warning: q" << i + 1 << " = " << q[i] << " mm is outside the stroke ["
                  << g.limits.q_min.value_or(-HUGE_VAL) << ", " << g.limits.q_max.value_or(HUGE_VAL) << "] mm\n";
    const Pose seed = !o->seed.empty() ? poseFromCli(o->seed, "--seed") : g.home.t.z() > 0 ? g.home : seedAboveBase(g, q);
    FkOptions fo;
    fo.max_iterations = o->max_iterations;
    FkResult r = forwardKinematics(g, q, seed, fo);
    // Eq. 1 has a mirror solution through the base plane; a platform is above its base.
    if (r.ok() && r.pose.t.z() <= 0) {
      r.status = FkStatus::NotConverged;
      r.reason = "converged to the mirror pose below the base (z = " + std::to_string(r.pose.t.z()) +
                 " mm): give --seed near the real pose, or a home: pose in the platform file";
    }
    if (o->json) {
      nlohmann::json j{{"status", toString(r.status)}, {"iterations", r.iterations}, {"residual_mm", r.residual},
                       {"rcond", r.rcond}, {"reason", r.reason}};
      if (r.ok()) j["pose"] = toJson(r.pose);
      std::cout << j.dump(2) << "\n";
    } else if (r.ok()) {
      std::printf("t = [%.9f, %.9f, %.9f] mm\n(alpha, beta, gamma) = (%.9f, %.9f, %.9f) deg\n", r.pose.t[0],
                  r.pose.t[1], r.pose.t[2], rad2deg(r.pose.angles[0]), rad2deg(r.pose.angles[1]),
                  rad2deg(r.pose.angles[2]));
      std::printf("converged in %d iterations, leg residual %.2e mm, rcond(J_Sr) %.3g\n", r.iterations, r.residual,
                  r.rcond);
    }
    if (!r.ok()) throw Exit{exit_code::kFailed, std::string("forward kinematics ") + toString(r.status) + ": " + r.reason};
  });
}

}  // namespace stewart::cli
