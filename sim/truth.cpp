#include "sim/truth.hpp"

#include "kinematics/accuracy.hpp"
#include "common/atomic_file.hpp"
#include "kinematics/forward_kinematics.hpp"
#include "kinematics/geometry_yaml.hpp"
#include "common/yaml_util.hpp"

#include <array>
#include <cmath>
#include <random>
#include <sstream>

namespace stewart::sim {

ErrorStats beforeCalibrationError(const Geometry& nominal, const Geometry& truth, const PoseSetSpec& box, int n,
                                  std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<PoseError> e;
  FkWorkspace ws;
  for (const Pose& X : randomWorkspacePoses(nominal, box, n, rng)) {
    const FkResult r = forwardKinematics(truth, inverseKinematics(nominal, X).q, X, ws);
    if (r.ok()) e.push_back(poseError(r.pose, X));
  }
  return errorStats(e);
}

Truth drawTruth(const Geometry& nominal, const TruthOptions& opt, ErrorStats* before) {
  std::mt19937_64 rng(opt.seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Vec42 unit;
  for (int k = 0; k < kParams; ++k) unit[k] = u(rng);
  Truth t;
  double scale = opt.error_mm > 0 ? opt.error_mm : 1.0;
  if (opt.error_mm <= 0) {
    // The pose error is first-order linear in δζ: two rescalings hit the target.
    for (int it = 0; it < 3; ++it) {
      const ErrorStats s = beforeCalibrationError(nominal, nominal.perturbed(unit * scale), opt.workspace,
                                                  opt.evaluation_poses, opt.seed + 1);
      if (s.mean_mm <= 0) break;
      scale *= opt.target_mean_position_mm / s.mean_mm;
    }
  }
  t.delta_zeta = unit * scale;
  t.geometry = nominal.perturbed(t.delta_zeta);
  t.geometry.name = nominal.name + "-truth";
  if (before)
    *before = beforeCalibrationError(nominal, t.geometry, opt.workspace, opt.evaluation_poses, opt.seed + 1);
  return t;
}

std::string truthToYaml(const Truth& t) {
  std::ostringstream os;
  // The actuators' scale also as the geometry's k_i (leg length S_i + q_i·(1 + k_i), k_i = scale_i − 1), so that
  // every geometry reader (stewart evaluate --truth, stewart identify) sees the true rig.
  Geometry g = t.geometry;
  for (int i = 0; i < kLegs; ++i) g.k[i] = t.effects.actuator_scale[i] - 1.0;
  os << geometryToYaml(g, {{"source", "stewart-sim truth (nominal + delta_zeta)"}});
  os.precision(17);
  os << "truth:\n  delta_zeta_mm: [";
  for (int k = 0; k < kParams; ++k) os << (k ? ", " : "") << t.delta_zeta[k];
  os << "]\n  actuator_scale: [";
  for (int i = 0; i < kLegs; ++i) os << (i ? ", " : "") << t.effects.actuator_scale[i];
  os << "]\n  backlash_mm: " << t.effects.backlash_mm << "\n";
  return os.str();
}

std::string saveTruth(const std::string& path, const Truth& t) { return writeFileAtomically(path, truthToYaml(t)); }

Truth loadTruth(const std::string& path, const Geometry& nominal) {
  Truth t;
  const yaml::Ctx top = yaml::loadFile(path);
  t.geometry = geometryFromYaml(top);
  t.delta_zeta = t.geometry.parameters() - nominal.parameters();
  // The simulator applies the scale to the extensions itself (SimulatedController::trueExtensions): a geometry
  // k_i becomes the scale (1 + k_i) and leaves the geometry, else it would count twice.
  const std::array<double, kLegs> k = t.geometry.k;
  t.geometry.k = {};
  for (int i = 0; i < kLegs; ++i) t.effects.actuator_scale[i] = 1.0 + k[i];
  if (top.has("truth")) {
    const yaml::Ctx tr = top.child("truth");
    tr.has("delta_zeta_mm");  // written for the reader; recomputed from the geometry against the nominal
    if (tr.has("actuator_scale")) {
      const yaml::Ctx c = tr.child("actuator_scale");
      const auto v = c.numbers(kLegs);
      const bool with_k = top.has("actuator_scale");
      for (int i = 0; i < kLegs; ++i) {
        if (!(v[i] > 0.5 && v[i] < 1.5)) c.at(i).fail("actuator scale must be near 1 (0.5 … 1.5)");
        if (with_k && std::abs(v[i] - (1.0 + k[i])) > 1e-12)
          c.at(i).fail("disagrees with the top-level actuator_scale (k_i = scale_i - 1): give one of them");
        t.effects.actuator_scale[i] = v[i];
      }
    }
    if (tr.has("backlash_mm")) {
      const yaml::Ctx c = tr.child("backlash_mm");
      if (!(c.number() >= 0 && c.number() < 10)) c.fail("backlash must be in [0, 10) mm");
      t.effects.backlash_mm = c.number();
    }
  }
  yaml::warnKeys(top, {"metadata"});
  return t;
}

}  // namespace stewart::sim
