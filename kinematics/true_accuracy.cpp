#include "kinematics/true_accuracy.hpp"

#include "kinematics/forward_kinematics.hpp"
#include "kinematics/inverse_kinematics.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <random>

namespace stewart {

std::vector<Pose> accuracyGrid(const Geometry& g, const PoseSetSpec& spec, int min_poses) {
  PoseSetSpec dense = spec;
  dense.position_nodes = {4, 4, 4};
  dense.position_centre = false;
  dense.orientation_nodes = {2, 2, 2};
  dense.orientation_centre = true;
  std::vector<Pose> out = gridPoseSet(g, dense).poses;
  if (static_cast<int>(out.size()) < min_poses) {
    const PoseSet extra = haltonPoseSet(g, spec, min_poses - static_cast<int>(out.size()));
    out.insert(out.end(), extra.poses.begin(), extra.poses.end());
  }
  return out;
}

TrueAccuracy trueAccuracy(const Geometry& truth, const Geometry& model, const std::vector<Pose>& grid) {
  TrueAccuracy r;
  FkWorkspace ws;
  for (const Pose& X : grid) {
    const IkResult ik = inverseKinematics(model, X);
    if (!ik.ok) {
      ++r.failures;
      continue;
    }
    const FkResult reached = forwardKinematics(truth, ik.q, X, ws);
    if (!reached.ok()) {
      ++r.failures;
      continue;
    }
    r.commanded.push_back(X);
    r.errors.push_back(poseError(reached.pose, X));
    r.difference.push_back(poseDifference(reached.pose, X));
  }
  r.stats = errorStats(r.errors);
  return r;
}

namespace {

/// L with L·Lᵀ = C (eigen-decomposition: semi-definite covariances too); false when C is not PSD.
bool covarianceFactor(const Eigen::MatrixXd& C, Eigen::MatrixXd& L) {
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (C + C.transpose()));
  if (eig.info() != Eigen::Success || eig.eigenvalues().minCoeff() < -1e-9 * std::max(1e-300, eig.eigenvalues().maxCoeff()))
    return false;
  L = eig.eigenvectors() * eig.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
  return true;
}

/// exp(−ξ) for a small ξ = (ρ, φ): what commanding X then reaches is exp(−ξ)·X.
Eigen::Isometry3d frameErrorInverse(const Vec6& xi) {
  Eigen::Isometry3d E = Eigen::Isometry3d::Identity();
  const double angle = xi.tail<3>().norm();
  if (angle > 0) E.linear() = Eigen::AngleAxisd(angle, xi.tail<3>() / angle).toRotationMatrix();
  E.translation() = xi.head<3>();
  return E.inverse();
}

}  // namespace

PredictedAccuracy predictedAccuracy(const ErrorModel& error_model, const Geometry& g, const Eigen::MatrixXd& covariance,
                                    const std::vector<Pose>& grid, int draws, std::uint64_t seed,
                                    const Mat6* frame_covariance) {
  PredictedAccuracy r;
  const Eigen::Index np = error_model.size();
  if (covariance.rows() != np || covariance.cols() != np) {
    r.failure = "the covariance is " + std::to_string(covariance.rows()) + " x " + std::to_string(covariance.cols()) +
                ", the error model '" + error_model.name + "' has " + std::to_string(np) + " parameters";
    return r;
  }
  // δp = L·z, L·Lᵀ = covariance (semi-definite covariances of rank-deficient fits too); ξ = L_f·z_f likewise.
  Eigen::MatrixXd L, L_f;
  if (!covarianceFactor(covariance, L)) {
    r.failure = "the covariance is not positive semi-definite";
    return r;
  }
  if (frame_covariance && !covarianceFactor(*frame_covariance, L_f)) {
    r.failure = "the frame covariance is not positive semi-definite";
    return r;
  }
  std::vector<Eigen::MatrixXd> GL;  // G·L per usable grid pose
  std::vector<Pose> X;
  Eigen::MatrixXd G(6, np);
  for (const Pose& x : grid) {
    const IkResult ik = inverseKinematics(g, x);
    if (!ik.ok || !modelJacobian(error_model, g, x, ik.q, 1.0, G)) {
      ++r.failures;
      continue;
    }
    GL.push_back(G * L);
    X.push_back(x);
  }
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01;
  Eigen::VectorXd z(np);
  std::vector<PoseError> errors(X.size());
  std::vector<double> means;
  for (int d = 0; d < draws; ++d) {
    for (Eigen::Index k = 0; k < np; ++k) z[k] = n01(rng);
    Eigen::Isometry3d E_inv = Eigen::Isometry3d::Identity();
    if (frame_covariance) {
      Vec6 z_f;
      for (int k = 0; k < 6; ++k) z_f[k] = n01(rng);
      E_inv = frameErrorInverse(L_f * z_f);
    }
    for (std::size_t j = 0; j < X.size(); ++j) {
      const Vec6 dX = GL[j] * z;
      Pose reached = X[j];
      reached.t += dX.head<3>();
      reached.angles += dX.tail<3>();
      if (frame_covariance) poseFromIsometry(E_inv * toIsometry(reached), reached);
      errors[j] = poseError(reached, X[j]);
    }
    const ErrorStats s = errorStats(errors);
    means.push_back(s.mean_mm);
    r.stats.mean_mm += s.mean_mm / draws;
    r.stats.max_mm += s.max_mm / draws;
    r.stats.rms_mm += s.rms_mm / draws;
    r.stats.mean_deg += s.mean_deg / draws;
    r.stats.max_deg += s.max_deg / draws;
    r.stats.rms_deg += s.rms_deg / draws;
  }
  r.stats.n = static_cast<int>(X.size());
  r.draws = draws;
  if (!means.empty()) {
    std::sort(means.begin(), means.end());
    r.mean_mm_p10 = means[means.size() / 10];
    r.mean_mm_p90 = means[means.size() * 9 / 10];
  }
  return r;
}

}  // namespace stewart
