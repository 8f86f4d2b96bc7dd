// stewart fk: pose from actuator readings (Newton–Raphson on Eq. 1).
#include "common.hpp"

#include "kinematics/forward_kinematics.hpp"

#include <cstdio>
#include <iostream>
#include <memory>

namespace stewart::cli {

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
    if (!q.allFinite()) throw Exit{2, "--q: values must be finite numbers"};
    const Pose seed = o->seed.empty() ? g.home : poseFromCli(o->seed, "--seed");
    FkOptions fo;
    fo.max_iterations = o->max_iterations;
    const FkResult r = forwardKinematics(g, q, seed, fo);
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
    if (!r.ok()) throw Exit{1, std::string("forward kinematics ") + toString(r.status) + ": " + r.reason};
  });
}

}  // namespace stewart::cli
