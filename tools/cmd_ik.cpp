// stewart ik: leg lengths and actuator readings of a pose (Eq. 1), with the workspace check.
#include "common.hpp"

#include "kinematics/workspace.hpp"

#include <cstdio>
#include <iostream>
#include <memory>

namespace stewart::cli {

void registerIk(CLI::App& app) {
  struct Opts {
    std::string platform;
    std::vector<double> pose;
    bool from_home = false, json = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* c = app.add_subcommand("ik", "Inverse kinematics (Eq. 1): leg lengths and actuator readings q of a pose");
  addPlatformOption(*c, o->platform);
  c->add_option("--pose", o->pose, "X Y Z (mm) ALPHA BETA GAMMA (deg): pose of {A} in {B}")->expected(6)->required();
  c->add_flag("--from-home", o->from_home, "--pose is relative to the platform's home pose");
  c->add_flag("--json", o->json, "Print JSON");
  c->callback([o] {
    const Geometry g = loadPlatform(o->platform);
    Pose p = poseFromCli(o->pose, "--pose");
    if (o->from_home) p = Pose{g.home.t + p.t, g.home.angles + p.angles};
    const IkResult ik = inverseKinematics(g, p);
    if (!ik.ok) throw Exit{exit_code::kBadInput, ik.reason};
    const WorkspaceCheck ws = checkWorkspace(g, p);
    if (o->json) {
      nlohmann::json j{{"pose", toJson(p)},
                       {"leg_length_mm", std::vector<double>(ik.length.data(), ik.length.data() + 6)},
                       {"q_mm", std::vector<double>(ik.q.data(), ik.q.data() + 6)},
                       {"in_workspace", ws.ok()},
                       {"workspace", describe(g, ws)},
                       {"max_base_joint_angle_deg", rad2deg(ws.max_base_joint_angle)},
                       {"max_platform_joint_angle_deg", rad2deg(ws.max_platform_joint_angle)},
                       {"min_leg_distance_mm", ws.min_leg_distance}};
      std::cout << j.dump(2) << "\n";
    } else {
      std::printf("pose t = [%.4f, %.4f, %.4f] mm, (alpha, beta, gamma) = (%.4f, %.4f, %.4f) deg\n", p.t[0], p.t[1],
                  p.t[2], rad2deg(p.angles[0]), rad2deg(p.angles[1]), rad2deg(p.angles[2]));
      std::printf("leg   length (mm)        q (mm)\n");
      for (int i = 0; i < kLegs; ++i) std::printf("%3d   %12.6f   %12.6f\n", i + 1, ik.length[i], ik.q[i]);
      std::printf("joint angles: base %.2f deg, platform %.2f deg; closest legs %.1f mm apart\n",
                  rad2deg(ws.max_base_joint_angle), rad2deg(ws.max_platform_joint_angle), ws.min_leg_distance);
      std::printf("workspace: %s\n", describe(g, ws).c_str());
    }
    if (!ws.ok()) throw Exit{exit_code::kFailed, "pose is outside the workspace of '" + g.name + "': " + describe(g, ws)};
  });
}

}  // namespace stewart::cli
