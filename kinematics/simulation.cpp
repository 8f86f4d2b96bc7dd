#include "kinematics/simulation.hpp"

#include <iomanip>
#include <sstream>

namespace stewart {

namespace {

struct Noise {
  std::mt19937_64& rng;
  double sp, so;
  Pose apply(Pose p) {
    std::normal_distribution<double> n(0.0, 1.0);
    if (sp > 0)
      for (int k = 0; k < 3; ++k) p.t[k] += sp * n(rng);
    if (so > 0)
      for (int k = 0; k < 3; ++k) p.angles[k] += so * n(rng);
    return p;
  }
};

}  // namespace

SimulationReport simulateIdentification(const Geometry& nominal, const SimulationOptions& opt) {
  SimulationReport rep;
  rep.options = opt;
  rep.nominal = nominal;
  std::mt19937_64 rng(opt.seed);

  // Step 1: nominal measurement pose set X.
  rep.pose_set = measurementPoseSet(nominal, opt.spec, opt.poses);
  if (static_cast<int>(rep.pose_set.poses.size()) < opt.identification.min_poses) {
    rep.failure = "only " + std::to_string(rep.pose_set.poses.size()) + " of the requested poses are inside the workspace";
    return rep;
  }
  // Step 2: the true geometry and the actual (measured) pose set.
  std::uniform_real_distribution<double> u(-opt.error_mm, opt.error_mm);
  for (int k = 0; k < kParams; ++k) rep.true_delta[k] = u(rng);
  rep.truth = nominal.perturbed(rep.true_delta);
  rep.truth.name = nominal.name + "+delta";
  Noise noise{rng, opt.noise_mm, opt.noise_rad};
  std::vector<Sample> samples;
  FkWorkspace ws;
  for (const Pose& X : rep.pose_set.poses) {
    const IkResult ik = inverseKinematics(nominal, X);
    const FkResult actual = forwardKinematics(rep.truth, ik.q, X, ws);
    if (!actual.ok()) {
      rep.failure = "forward kinematics of the true geometry failed: " + actual.reason;
      return rep;
    }
    Sample s;
    s.q = ik.q;
    s.measured = noise.apply(actual.pose);
    samples.push_back(s);
  }
  const double r_a = nominal.r_a();
  rep.condition_number_dimensionless = conditionNumber(stackedErrorModel(nominal, rep.pose_set.poses, r_a));
  rep.condition_number_dimensional = conditionNumber(stackedErrorModel(nominal, rep.pose_set.poses, 1.0));

  // Steps 3–5.
  IdentificationOptions io = opt.identification;
  if (io.sigma_position_mm == 0 && io.sigma_orientation_rad == 0 && opt.noise_mm > 0 && opt.noise_rad > 0) {
    io.sigma_position_mm = opt.noise_mm;
    io.sigma_orientation_rad = opt.noise_rad;
  }
  rep.summary = identify(nominal, samples, io);
  rep.max_abs_param_error_mm = (rep.summary.delta_zeta - rep.true_delta).cwiseAbs().maxCoeff();

  // Held-out validation: commanded X_v, legs q_v = IK_nominal(X_v), actual
  // FK_true(q_v) measured with noise; compare each model's FK(q_v).
  const std::vector<Pose> val = randomWorkspacePoses(nominal, opt.spec, opt.validation, rng);
  std::vector<PoseError> before, after, oracle;
  for (const Pose& X : val) {
    const IkResult ik = inverseKinematics(nominal, X);
    const FkResult actual = forwardKinematics(rep.truth, ik.q, X, ws);
    const FkResult model = forwardKinematics(rep.summary.identified, ik.q, X, ws);
    if (!actual.ok() || !model.ok()) {
      ++rep.validation_fk_failures;
      continue;
    }
    const Pose measured = noise.apply(actual.pose);
    before.push_back(poseError(measured, X));
    after.push_back(poseError(measured, model.pose));
    oracle.push_back(poseError(measured, actual.pose));
  }
  rep.validation_before = before;
  rep.validation_after = after;
  rep.validation_oracle = oracle;
  rep.validation.before = errorStats(before);
  rep.validation.after = errorStats(after);
  rep.oracle = errorStats(oracle);
  rep.true_accuracy = trueAccuracy(rep.truth, rep.summary.identified, accuracyGrid(nominal, opt.spec));
  return rep;
}

std::string SimulationReport::text() const {
  std::ostringstream os;
  if (!failure.empty()) {
    os << "simulation failed: " << failure << "\n";
    return os.str();
  }
  os << "Paper §3 simulation: " << pose_set.poses.size() << " measurement poses (" << pose_set.rejected.size()
     << " grid nodes rejected), seed " << options.seed << ", delta_zeta uniform in +/-" << options.error_mm
     << " mm, noise " << options.noise_mm << " mm / " << rad2deg(options.noise_rad) << " deg\n\n";
  os << std::scientific << std::setprecision(3);
  os << "cond(J_Sr^-1 J_Pr), dimensionless (Eq. 13): " << condition_number_dimensionless
     << "   (paper, its 72 poses: 2.61e3)\n";
  os << "cond(J_S^-1 J_P), plain mm / rad          : " << condition_number_dimensional << "\n";
  os << "max |identified - true| parameter error    : " << max_abs_param_error_mm
     << " mm   (paper: 1.820e-11 at worst)\n\n";
  os << summary.FullReport() << "\n";
  os << formatTable3(summary, &true_delta) << "\n";
  os << "Validation on " << validation.after.n << " held-out workspace poses (" << validation_fk_failures
     << " FK failures):\n";
  os << formatTable4(validation);
  os << std::fixed << std::setprecision(4);
  os << "  oracle (true geometry, the noise floor): mean dP " << oracle.mean_mm << " mm, mean dPhi " << oracle.mean_deg
     << " deg\n";
  os << "  true accuracy after compensation (command X -> IK identified -> FK true, " << true_accuracy.stats.n
     << " grid poses): mean dP " << true_accuracy.stats.mean_mm << " / max " << true_accuracy.stats.max_mm
     << " mm, mean dPhi " << true_accuracy.stats.mean_deg << " deg\n";
  if (oracle.mean_mm > 0)
    os << "  after / oracle, mean position: " << std::setprecision(3) << validation.after.mean_mm / oracle.mean_mm << "\n";
  return os.str();
}

}  // namespace stewart
