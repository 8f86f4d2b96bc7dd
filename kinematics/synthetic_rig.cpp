#include "kinematics/synthetic_rig.hpp"

#include <algorithm>
#include <random>

namespace stewart {

namespace {

bool measure(const Geometry& nominal, const Geometry& truth, const Pose& X, std::mt19937_64& rng,
             const SyntheticRigOptions& opt, FkWorkspace& ws, Sample& out) {
  std::normal_distribution<double> n01(0.0, 1.0);
  out.q = inverseKinematics(nominal, X).q;
  const FkResult actual = forwardKinematics(truth, out.q, X, ws);
  if (!actual.ok()) return false;
  out.measured = actual.pose;
  for (int k = 0; k < 3; ++k) out.measured.t[k] += opt.noise_mm * n01(rng);
  for (int k = 0; k < 3; ++k) out.measured.angles[k] += opt.noise_rad * n01(rng);
  return true;
}

}  // namespace

SyntheticRig makeSyntheticRig(const Geometry& nominal, const SyntheticRigOptions& opt) {
  SyntheticRig rig;
  std::mt19937_64 rng(opt.seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < kParams; ++k) rig.true_delta[k] = opt.error_mm * u(rng);
  rig.truth = nominal.perturbed(rig.true_delta);
  for (int i = 0; i < kLegs; ++i) rig.truth.k[i] = opt.scale_error * (u(rng) < 0 ? -1.0 : 1.0);
  rig.truth.name = nominal.name + "+truth";
  rig.commanded = opt.commanded.empty() ? measurementPoseSet(nominal, opt.spec, opt.poses).poses : opt.commanded;
  FkWorkspace ws;
  for (const Pose& X : rig.commanded) {
    Sample s;
    if (!measure(nominal, rig.truth, X, rng, opt, ws, s)) {
      rig.failure = "forward kinematics of the true geometry failed at a commanded pose";
      return rig;
    }
    rig.calibration.push_back(s);
  }
  // Gross outliers: distinct samples, position displaced by outlier_mm in a random direction.
  std::vector<int> idx(rig.calibration.size());
  for (std::size_t j = 0; j < idx.size(); ++j) idx[j] = static_cast<int>(j);
  std::shuffle(idx.begin(), idx.end(), rng);
  std::normal_distribution<double> n01(0.0, 1.0);
  for (int k = 0; k < opt.outliers && k < static_cast<int>(idx.size()); ++k) {
    const Vec3 dir = Vec3(n01(rng), n01(rng), n01(rng)).normalized();
    rig.calibration[static_cast<std::size_t>(idx[static_cast<std::size_t>(k)])].measured.t += opt.outlier_mm * dir;
    rig.outlier_indices.push_back(idx[static_cast<std::size_t>(k)]);
  }
  std::sort(rig.outlier_indices.begin(), rig.outlier_indices.end());
  for (const Pose& X : randomWorkspacePoses(nominal, opt.spec, opt.validation, rng)) {
    Sample s;
    if (measure(nominal, rig.truth, X, rng, opt, ws, s)) rig.validation.push_back(s);
  }
  return rig;
}

IdentificationOptions knownNoiseOptions(RobustLoss robust, const std::string& model, const SyntheticRigOptions& rig) {
  IdentificationOptions o;
  o.robust = robust;
  o.model = model;
  o.sigma_position_mm = rig.noise_mm;
  o.sigma_orientation_rad = rig.noise_rad;
  return o;
}

SyntheticCalibration calibrateSynthetic(const Geometry& nominal, const SyntheticRigOptions& rig_opt,
                                        const IdentificationOptions& id_opt, const std::vector<Pose>& grid) {
  SyntheticCalibration c;
  c.rig = makeSyntheticRig(nominal, rig_opt);
  c.summary = identify(nominal, c.rig.calibration, id_opt);
  c.accuracy = trueAccuracy(c.rig.truth, c.summary.identified, grid);
  return c;
}

}  // namespace stewart
