#include "kinematics/identification.hpp"

#include "kinematics/small_math.hpp"

#include "kinematics/chi2.hpp"
#include "kinematics/jacobians.hpp"
#include "kinematics/model_check.hpp"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

namespace stewart {

namespace {

/// Row scaling D of the pose error: δX_r = D·δX, D = diag(1/r_a ×3, 1 ×3).
Vec6 rowScale(double r_a) {
  Vec6 d;
  d << 1 / r_a, 1 / r_a, 1 / r_a, 1, 1, 1;
  return d;
}

/// Whitening matrix W (W·C_r·Wᵀ = I) of one pose block, or identity.
Mat6 whitening(const Sample& s, const IdentificationOptions& opt, const Vec6& D) {
  Mat6 C;
  if (s.has_covariance) {
    C = s.covariance;
  } else if (opt.sigma_position_mm > 0 && opt.sigma_orientation_rad > 0) {
    Vec6 v;
    v << Vec3::Constant(opt.sigma_position_mm * opt.sigma_position_mm),
        Vec3::Constant(opt.sigma_orientation_rad * opt.sigma_orientation_rad);
    C = v.asDiagonal();
  } else {
    return Mat6::Identity();
  }
  const Mat6 Cr = D.asDiagonal() * C * D.asDiagonal();
  Eigen::LLT<Mat6> llt(Cr);
  if (llt.info() != Eigen::Success) return Mat6::Identity();
  return llt.matrixL().solve(Mat6::Identity());
}

/// Median of |e| of a good sample in units of the per-component σ: √(χ²₆ median).
constexpr double kChi6Median = 2.31256;

double robustWeight(RobustLoss loss, double u, double c) {
  switch (loss) {
    case RobustLoss::None: return 1.0;
    case RobustLoss::Huber: return u <= c ? 1.0 : c / u;
    case RobustLoss::Cauchy: return 1.0 / (1.0 + (u / c) * (u / c));
  }
  return 1.0;
}

/// Step by the normal equations AᵀA·x = Aᵀb into ws.svd.x; false when the
/// Cholesky factor shows (near) rank deficiency (then the caller uses the SVD).
bool fastStep(IdentificationWorkspace& ws) {
  const Eigen::Index n = ws.A.cols();
  ws.N.setZero(n, n);
  ws.N.selfadjointView<Eigen::Lower>().rankUpdate(ws.A.transpose());
  const Eigen::LLT<Eigen::MatrixXd> llt(ws.N.selfadjointView<Eigen::Lower>());
  if (llt.info() != Eigen::Success) return false;
  const Eigen::VectorXd d = llt.matrixLLT().diagonal();
  if (!(d.minCoeff() > 1e-7 * d.maxCoeff())) return false;  // cond(A) > ~1e7: let the SVD decide
  ws.svd.x = llt.solve(ws.A.transpose() * ws.b);
  return ws.svd.x.allFinite();
}

}  // namespace

Mat6 sampleWhitening(const Sample& s, const IdentificationOptions& opt, double scale) {
  return whitening(s, opt, rowScale(scale));
}

Eigen::MatrixXd stackedErrorModel(const Geometry& g, const std::vector<Pose>& poses, double r_a) {
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(6 * static_cast<Eigen::Index>(poses.size()), kParams);
  Mat6x42 G;
  for (std::size_t j = 0; j < poses.size(); ++j)
    if (errorModel(g, poses[j], r_a, G)) A.block<6, kParams>(6 * j, 0) = G;
  return A;
}

namespace {

/// σ of the prior's pseudo-observations in r-units (lengths over the scale, k_i as they are).
Eigen::VectorXd priorSigmaR(const ErrorModel& model, const IdentificationOptions& opt, double scale) {
  Eigen::VectorXd r(model.size());
  for (int k = 0; k < model.size(); ++k) r[k] = model.isLength(k) ? opt.prior_sigma_mm / scale : opt.prior_sigma_scale;
  return r;
}

/// Parameter covariance (r-units) with the measurements' covariances inflated by `s` (≥ 1; 1: as given).
/// Whitened rows (and the prior) give (AᵀA)⁻¹ = V·Σ⁻²·Vᵀ, with the data rows' normal matrix divided by s when
/// inflated (the prior rows stay); ordinary least squares with known noise the sandwich
/// s·(AᵀA)⁻¹·Aᵀ·C·A·(AᵀA)⁻¹, C = blockdiag(W_j⁻¹·W_j⁻ᵀ).
Eigen::MatrixXd parameterCovariance(const Eigen::MatrixXd& A_white, const Eigen::MatrixXd& A_plain,
                                    const Eigen::MatrixXd& AtAinv, const std::vector<std::size_t>& acc,
                                    bool whiten_rows, const Eigen::VectorXd& prior_sigma_r, double s,
                                    IdentificationWorkspace& ws) {
  const Eigen::Index np = AtAinv.rows();
  if (whiten_rows) {
    if (s == 1.0) return AtAinv;
    if (prior_sigma_r.size() == 0) return s * AtAinv;
    Eigen::MatrixXd N = A_white.transpose() * A_white / s;  // the data rows, inflated
    N.diagonal() += prior_sigma_r.cwiseAbs2().cwiseInverse();  // the prior's rows p_k / σ_k
    return N.ldlt().solve(Eigen::MatrixXd::Identity(np, np));
  }
  Eigen::MatrixXd AtCA = Eigen::MatrixXd::Zero(np, np);
  for (std::size_t a = 0; a < acc.size(); ++a) {
    const Eigen::MatrixXd LtG =
        ws.W[acc[a]].transpose().partialPivLu().solve(A_plain.middleRows(6 * static_cast<Eigen::Index>(a), 6));
    AtCA.noalias() += LtG.transpose() * LtG;
  }
  return s * (AtAinv * AtCA * AtAinv);
}

/// After the iteration: condition number, standard deviations, the model
/// check, the observability report and the per-sample table. ws.A / ws.b /
/// ws.A_plain / ws.svd hold the last linearisation (at the solution).
///
/// Memory ([R1] item 5): the last iteration weighs every accepted sample by 1, so without a
/// prior ws.A already holds the plain rows (no whitening) or the whitened ones (whitening):
/// they are used from there instead of a second and third 6n × p copy (ws.A_plain is only
/// filled with a prior or whitening, ws.A_white only when ws.A cannot stand in for it).
void finishSummary(IdentificationSummary& sum, const std::vector<Sample>& samples, const IdentificationOptions& opt,
                   const ErrorModel& model, const Eigen::VectorXd& unit, bool noise_model, bool whiten_rows,
                   bool prior, double s_robust, const std::vector<char>& rejected, IdentificationWorkspace& ws) {
  const std::size_t n = samples.size();
  const int np = model.size();
  const double scale = opt.dimensionless ? sum.r_a : 1.0;
  const bool plain_in_A = !whiten_rows && !prior, white_in_A = (whiten_rows || !noise_model) && !prior;
  const Eigen::MatrixXd& A_plain = plain_in_A ? ws.A : ws.A_plain;
  const Eigen::Index m0 = A_plain.rows();
  // Condition number of the unweighted model (the paper's cond(J_Sr⁻¹·J_Pr)).
  sum.condition_number = (whiten_rows || prior) ? conditionNumber(A_plain) : ws.svd.condition_number;
  if (sum.rank < np) {
    sum.converged = false;
    sum.termination += "; the model is rank deficient (rank " + std::to_string(sum.rank) + " < " +
                       std::to_string(np) + "): some parameters are not identifiable from these poses";
  }
  // Whitened rows and residuals of the accepted samples (σ units; plain r-units without a noise model).
  ws.A_white.resize(white_in_A ? 0 : m0, np);
  ws.b_white.resize(m0);
  Eigen::Index row = 0;
  std::vector<std::size_t> acc;
  for (std::size_t j = 0; j < n; ++j) {
    if (!ws.usable[j] || rejected[j]) continue;
    acc.push_back(j);
    const Vec6 dXr = rowScale(scale).asDiagonal() * poseDifference(samples[j].measured, ws.current[j]);
    if (!white_in_A) ws.A_white.middleRows(row, 6) = ws.W[j] * A_plain.middleRows(row, 6);
    ws.b_white.segment<6>(row) = ws.W[j] * dXr;
    row += 6;
  }
  const Eigen::MatrixXd& A_white = white_in_A ? ws.A : ws.A_white;

  // (AᵀA)⁻¹ = V·Σ⁻²·Vᵀ of the last linearisation: the hat matrix's trace and the parameter covariance.
  const Eigen::VectorXd& sv = ws.svd.singular_values;
  const Eigen::MatrixXd AtAinv = ws.svd.V * sv.cwiseInverse().cwiseAbs2().asDiagonal() * ws.svd.V.transpose();

  // Model check (needs σ): χ² of the whitened residuals at the solution.
  if (noise_model) {
    double p_eff = sum.rank;
    if (prior) p_eff = (AtAinv * (A_white.transpose() * A_white)).trace();  // trace of the hat matrix
    std::vector<ExtensionColumns> cand;
    for (const auto& block : candidateExtensions(model)) {
      ErrorModel ext;
      ext.name = block->label();
      ext.blocks = {block};
      ExtensionColumns c{block->label(), Eigen::MatrixXd(m0, block->size())};
      Eigen::MatrixXd G(6, block->size());
      for (std::size_t a = 0; a < acc.size(); ++a) {
        if (!modelJacobian(ext, sum.identified, ws.current[acc[a]], samples[acc[a]].q, scale, G)) G.setZero();
        c.C.middleRows(6 * static_cast<Eigen::Index>(a), 6) = ws.W[acc[a]] * G;
      }
      cand.push_back(std::move(c));
    }
    sum.model_check = checkModel(A_white, ws.b_white, p_eff, cand, opt.model_check_alpha);
  } else {
    sum.model_check.note = "no measurement sigmas (sigma_position_mm / sigma_orientation_rad or covariances): "
                           "no residual test";
  }
  if (sum.rank == np && noise_model) {
    const double s = opt.scale_covariance_by_chi2 && sum.model_check.available
                         ? std::max(1.0, sum.model_check.chi2_per_dof) : 1.0;
    sum.covariance_scale = s;
    const Eigen::VectorXd prior_sigma_r = prior ? priorSigmaR(model, opt, scale) : Eigen::VectorXd();
    sum.covariance_params = unit.asDiagonal() *
                            parameterCovariance(A_white, A_plain, AtAinv, acc, whiten_rows, prior_sigma_r, s, ws) *
                            unit.asDiagonal();
    sum.std_dev_params = sum.covariance_params.diagonal().cwiseSqrt();
    sum.std_dev = sum.std_dev_params.head<kParams>();
    sum.has_std_dev = true;
  }
  if (noise_model || prior)  // else taken before the final solve, which overwrote ws.A (identify())
    sum.observability = observability(A_white, static_cast<int>(acc.size()), model, scale, noise_model);

  // Per-sample table at the solution.
  std::vector<double> dv;
  for (std::size_t j = 0; j < n; ++j) {
    if (!ws.usable[j]) continue;
    const Vec6 dXr = rowScale(scale).asDiagonal() * poseDifference(samples[j].measured, ws.current[j]);
    ws.d[j] = (ws.W[j] * dXr).norm();
    if (!rejected[j]) dv.push_back(ws.d[j]);
  }
  const double s_final = std::max(median(dv) / kChi6Median, 1e-300);
  sum.robust_scale = sum.robust != RobustLoss::None ? s_robust : s_final;
  for (std::size_t j = 0; j < n; ++j) {
    SampleResidual& r = sum.sample_residuals[j];
    if (!ws.usable[j]) continue;
    r.normalised = ws.d[j] / std::sqrt(6.0) / (noise_model ? 1.0 : s_final);
    r.chi2 = std::pow(ws.d[j] / s_final, 2);
    r.rejected = rejected[j] != 0;
    if (r.rejected) r.weight = 0.0;
  }
}

}  // namespace

IdentificationSummary identify(const Geometry& nominal, const std::vector<Sample>& samples,
                               const IdentificationOptions& opt, IdentificationWorkspace& ws) {
  IdentificationSummary sum;
  sum.nominal = nominal;
  sum.identified = nominal;
  sum.dimensionless = opt.dimensionless;
  sum.n_poses = static_cast<int>(samples.size());
  sum.model = opt.model;
  sum.robust = opt.robust;
  sum.prior_sigma_mm = opt.prior_sigma_mm;
  const double r_a = nominal.r_a();
  sum.r_a = r_a;
  const double scale = opt.dimensionless ? r_a : 1.0;  // Eq. 2: lengths / r_a
  const Vec6 D = rowScale(scale);

  ErrorModel model;
  std::string why_model;
  if (!makeErrorModel(opt.model, model, &why_model)) {
    sum.termination = why_model;
    return sum;
  }
  const int np = model.size();
  for (int k = 0; k < np; ++k) sum.parameter_names.push_back(model.parameterName(k));
  sum.delta_params = Eigen::VectorXd::Zero(np);
  sum.std_dev_params = Eigen::VectorXd::Zero(np);
  // Parameters in r-units (Eq. 2): lengths / scale, dimensionless ones as they are.
  Eigen::VectorXd unit(np);
  for (int k = 0; k < np; ++k) unit[k] = model.isLength(k) ? scale : 1.0;

  const std::string bad = nominal.validate();
  if (!bad.empty()) {
    sum.termination = "nominal geometry is invalid: " + bad;
    return sum;
  }
  const std::size_t n = samples.size();
  ws.current.resize(n);
  ws.usable.assign(n, 1);
  sum.sample_residuals.resize(n);
  for (std::size_t j = 0; j < n; ++j) {
    const Sample& s = samples[j];
    SampleResidual& sr = sum.sample_residuals[j];
    sr.index = static_cast<int>(j);
    std::string why;
    if (!s.q.allFinite()) why = "actuator readings contain NaN or inf";
    else if (!s.measured.allFinite()) why = "measured pose contains NaN or inf";
    else if (s.has_covariance && !s.covariance.allFinite()) why = "covariance contains NaN or inf";
    if (!why.empty()) {
      ws.usable[j] = 0;
      sr.weight = 0;
      sr.reason = "excluded: " + why;
      sum.excluded.push_back("sample " + std::to_string(j) + ": " + why);
    }
    ws.current[j] = s.measured;  // FK seed: the measured pose is close to the solution
  }

  // The noise model: σ given, or a covariance on every sample.
  const bool have_sigma = opt.sigma_position_mm > 0 && opt.sigma_orientation_rad > 0;
  bool all_cov = n > 0;
  for (std::size_t j = 0; j < n; ++j) all_cov = all_cov && (!ws.usable[j] || samples[j].has_covariance);
  const bool noise_model = have_sigma || all_cov;
  const bool prior = opt.prior_sigma_mm > 0;
  if (prior && !noise_model) {
    sum.termination = "a prior (prior_sigma_mm) needs the measurement sigmas to weigh it against the data: give "
                      "sigma_position_mm / sigma_orientation_rad or per-sample covariances";
    return sum;
  }
  const bool whiten_rows = opt.weight_by_covariance || prior;
  ws.W.assign(n, Mat6::Identity());
  double w_max = 0;
  for (std::size_t j = 0; j < n; ++j) {
    if (noise_model) ws.W[j] = whitening(samples[j], opt, D);
    if (ws.usable[j]) w_max = std::max(w_max, ws.W[j].cwiseAbs().maxCoeff());
  }
  // Residuals below ~1e-10 (dimensionless, before whitening) are round-off, never outliers.
  const double s_floor = 1e-10 * std::max(w_max, 1.0);
  const Eigen::VectorXd prior_sigma_r = priorSigmaR(model, opt, scale);

  Geometry zeta = nominal;
  const Eigen::VectorXd p_nom = model.parameters(nominal);
  Eigen::VectorXd p = p_nom;
  ws.w.assign(n, 1.0);
  ws.d.assign(n, 0.0);
  std::vector<char> rejected(n, 0);
  std::vector<double> prev_w;
  bool robust_phase = opt.robust != RobustLoss::None;
  const auto n_usable = std::count(ws.usable.begin(), ws.usable.end(), 1);
  if (robust_phase && 6.0 * static_cast<double>(n_usable) < opt.robust_min_redundancy * np) {
    robust_phase = false;
    sum.robust = RobustLoss::None;
    sum.robust_note = "robust estimation needs >= " +
                      std::to_string(static_cast<int>(std::ceil(opt.robust_min_redundancy * np / 6.0))) +
                      " poses for " + std::to_string(np) + " parameters (" + std::to_string(n_usable) +
                      " given): plain least squares, no outlier rejection";
  }
  int phase_iter = 0, compensations = 0;
  double prev_norm = -1, prev_cost = -1, s_robust = 0;
  double last_step_r = std::numeric_limits<double>::infinity();
  ws.G.resize(6, np);
  for (;;) {
    // Step 5 (and Step 3's first half): forward-solve every sample with ζ_k.
    int used = 0;
    for (std::size_t j = 0; j < n; ++j) {
      if (!ws.usable[j]) continue;
      const FkResult fk = forwardKinematics(zeta, samples[j].q, ws.current[j], ws.fk, opt.fk);
      if (!fk.ok()) {
        ws.usable[j] = 0;
        sum.sample_residuals[j].weight = 0;
        sum.sample_residuals[j].reason = std::string("excluded: forward kinematics ") + toString(fk.status);
        sum.excluded.push_back("sample " + std::to_string(j) + ": forward kinematics " + toString(fk.status) +
                               " at iteration " + std::to_string(compensations) + ": " + fk.reason);
        continue;
      }
      ws.current[j] = fk.pose;
      if (!rejected[j]) ++used;
    }
    if (used < opt.min_poses) {
      const int n_rej = static_cast<int>(std::count(rejected.begin(), rejected.end(), 1));
      sum.termination = "only " + std::to_string(used) + " usable poses" +
                        (n_rej ? " after rejecting " + std::to_string(n_rej) + " outlier(s)" : std::string()) +
                        ", at least " + std::to_string(opt.min_poses) +
                        " are needed (42 unknowns, 6 equations per pose)";
      sum.rejected.clear();
      for (std::size_t j = 0; j < n; ++j)
        if (rejected[j]) sum.rejected.push_back(static_cast<int>(j));
      sum.converged = false;
      return sum;
    }
    // Residuals δX_r (Eq. 10) and their whitened norms |W·δX_r|.
    for (std::size_t j = 0; j < n; ++j) {
      if (!ws.usable[j]) continue;
      const Vec6 dXr = D.asDiagonal() * poseDifference(samples[j].measured, ws.current[j]);
      ws.d[j] = (ws.W[j] * dXr).norm();
    }
    if (robust_phase) {  // IRLS: robust scale from the median, weights from the loss
      std::vector<double> dv;
      for (std::size_t j = 0; j < n; ++j)
        if (ws.usable[j]) dv.push_back(ws.d[j]);
      s_robust = std::max(median(dv) / kChi6Median, s_floor);
      for (std::size_t j = 0; j < n; ++j)
        ws.w[j] = ws.usable[j] ? robustWeight(opt.robust, ws.d[j] / s_robust, opt.robust_threshold) : 0.0;
    }
    const Eigen::Index m0 = 6 * used, m = m0 + (prior ? np : 0);
    ws.A.resize(m, np);
    ws.b.resize(m);
    const bool keep_plain = whiten_rows || prior;  // else ws.A holds the plain rows at the end (finishSummary)
    ws.A_plain.resize(keep_plain ? m0 : 0, np);
    IterationRecord rec;
    rec.iteration = compensations;
    rec.robust = robust_phase;
    rec.poses_used = used;
    Eigen::Index row = 0;
    double ss = 0, cost = 0;
    for (std::size_t j = 0; j < n; ++j) {
      if (!ws.usable[j] || rejected[j]) continue;
      const Vec6 dX = poseDifference(samples[j].measured, ws.current[j]);  // δX (mm, rad)
      const Vec6 dXr = D.asDiagonal() * dX;                                // δX_r (Eq. 10)
      ss += dXr.squaredNorm();
      cost += ws.w[j] * ws.d[j] * ws.d[j];
      const double dP = dX.head<3>().norm(), dPhi = rad2deg(dX.tail<3>().norm());  // Eq. 20
      rec.mean_position_mm += dP;
      rec.mean_orientation_deg += dPhi;
      rec.max_position_mm = std::max(rec.max_position_mm, dP);
      rec.max_orientation_deg = std::max(rec.max_orientation_deg, dPhi);
      if (!modelJacobian(model, zeta, ws.current[j], samples[j].q, scale, ws.G)) {
        sum.termination = "J_Sr is singular at sample " + std::to_string(j) +
                          ": a measurement pose is at a singular configuration";
        return sum;
      }
      const double sw = std::sqrt(ws.w[j]);
      if (keep_plain) ws.A_plain.middleRows(row, 6) = ws.G;
      if (whiten_rows) {
        ws.A.middleRows(row, 6) = sw * ws.W[j] * ws.G;
        ws.b.segment<6>(row) = sw * ws.W[j] * dXr;
      } else {
        ws.A.middleRows(row, 6) = sw * ws.G;
        ws.b.segment<6>(row) = sw * dXr;
      }
      row += 6;
    }
    if (prior) {  // pseudo-observations p ~ N(p_nom, σ_prior²), in r-units
      ws.A.bottomRows(np).setZero();
      for (int k = 0; k < np; ++k) {
        ws.A(m0 + k, k) = 1.0 / prior_sigma_r[k];
        ws.b[m0 + k] = -(p[k] - p_nom[k]) / unit[k] / prior_sigma_r[k];
      }
    }
    rec.residual_norm = std::sqrt(ss);
    rec.mean_position_mm /= used;
    rec.mean_orientation_deg /= used;

    if (robust_phase) {
      double dw = std::numeric_limits<double>::infinity();
      if (prev_w.size() == n) {
        dw = 0;
        for (std::size_t j = 0; j < n; ++j) dw = std::max(dw, std::abs(ws.w[j] - prev_w[j]));
      }
      const bool settled = phase_iter > 0 && dw < 1e-3 && std::abs(prev_cost - cost) <= 1e-4 * prev_cost;
      prev_w = ws.w;
      prev_cost = cost;
      if (settled || phase_iter >= opt.robust_max_iterations) {
        // Final rejection: χ² of each sample in units of the robust scale.
        const int nu = static_cast<int>(std::count(ws.usable.begin(), ws.usable.end(), 1));
        sum.rejection_chi2 = chi2Quantile(1.0 - opt.rejection_alpha / std::max(nu, 1), 6.0);
        for (std::size_t j = 0; j < n; ++j) {
          sum.sample_residuals[j].weight = ws.w[j];  // reported; the final phase weighs all accepted by 1
          ws.w[j] = 1.0;
          if (!ws.usable[j]) continue;
          const double c2 = std::pow(ws.d[j] / s_robust, 2);
          if (c2 > sum.rejection_chi2) {
            rejected[j] = 1;
            std::ostringstream why;
            why << std::setprecision(3) << "outlier: chi2 " << c2 << " > " << sum.rejection_chi2
                << " (6 dof, p < " << opt.rejection_alpha << "/" << nu << ")";
            sum.sample_residuals[j].reason = why.str();
          }
        }
        sum.history.push_back(rec);
        robust_phase = false;
        phase_iter = 0;
        continue;  // re-linearise at the same parameters without the rejected samples
      }
    }

    // Step 5: stopping rules (final phase: plain least squares on the accepted samples).
    std::string stop;
    if (!robust_phase) {
      if (rec.residual_norm <= opt.epsilon) {
        stop = "residual ||dX_r|| <= epsilon";
      } else if (phase_iter > 0 && last_step_r <= opt.step_tolerance) {
        stop = "last step ||d_zeta_r|| below tolerance (residual at round-off level)";
      } else if (phase_iter > 0 && std::abs(prev_norm - rec.residual_norm) <= opt.stationary_tolerance * prev_norm) {
        stop = "residual stationary (relative change below tolerance)";
      }
    }
    const bool at_max = !robust_phase && phase_iter >= opt.max_iterations;
    prev_norm = rec.residual_norm;

    // Step 3: least squares for δζ_r (Eq. 13). Intermediate steps by the normal
    // equations (Cholesky, a quarter of the cost); the last iteration — and any
    // step where the normal matrix is not clearly positive definite — by SVD,
    // for the singular values, rank and covariance at the solution.
    const bool last = !stop.empty() || at_max;
    if (last && !noise_model && !prior) {
      // Without σ the solution's stacked model is needed only for the observability report
      // (finishSummary): take it now and let the final QR work in ws.A's storage — no second
      // 6n × p copy ([R1] item 5; the same arithmetic, the same results).
      sum.observability = observability(ws.A, used, model, scale, false);
      solveLeastSquaresInPlace(ws.A, ws.b, opt.rank_rcond, ws.svd);  // ws.A keeps its size, holds the QR factor
      sum.singular_values = ws.svd.singular_values;
      sum.rank = ws.svd.rank;
    } else if (last || !fastStep(ws)) {
      solveLeastSquares(ws.A, ws.b, opt.rank_rcond, ws.svd);
      sum.singular_values = ws.svd.singular_values;
      sum.rank = ws.svd.rank;
    }
    if (last) {
      sum.history.push_back(rec);
      sum.converged = !stop.empty();
      sum.termination = stop.empty() ? "maximum number of iterations reached (" + std::to_string(opt.max_iterations) + ")" : stop;
      break;
    }
    // Step 4: compensate, ζ_{k+1} = ζ_k + δζ_r·r_a (Eq. 14).
    const Eigen::VectorXd step = ws.svd.x.cwiseProduct(unit);
    rec.step_norm_mm = step.norm();
    last_step_r = ws.svd.x.norm();
    sum.history.push_back(rec);
    p += step;
    zeta = model.withParameters(zeta, p);
    ++compensations;
    ++phase_iter;
  }
  sum.iterations = compensations;
  sum.identified = zeta;
  sum.delta_params = p - p_nom;
  sum.delta_zeta = sum.delta_params.head<kParams>();
  for (std::size_t j = 0; j < n; ++j)
    if (rejected[j]) sum.rejected.push_back(static_cast<int>(j));
  finishSummary(sum, samples, opt, model, unit, noise_model, whiten_rows, prior, s_robust, rejected, ws);
  return sum;
}

IdentificationSummary identify(const Geometry& nominal, const std::vector<Sample>& samples,
                               const IdentificationOptions& opt) {
  IdentificationWorkspace ws;
  return identify(nominal, samples, opt, ws);
}

std::string formatTable3(const IdentificationSummary& s, const Vec42* truth) {
  std::ostringstream os;
  os << "Table 3 — identified geometric parameter errors (mm)" << (truth ? ", next to the true ones" : "") << "\n";
  os << "  param    identified";
  if (s.has_std_dev) os << "    std.dev";
  if (truth) os << "        true    ident-true";
  os << "\n" << std::fixed;
  for (int k = 0; k < kParams; ++k) {
    os << "  " << std::left << std::setw(6) << parameterName(k) << std::right << std::setprecision(4) << std::setw(12)
       << s.delta_zeta[k];
    if (s.has_std_dev) os << std::setw(11) << s.std_dev[k];
    if (truth) os << std::setw(12) << (*truth)[k] << std::setw(13) << s.delta_zeta[k] - (*truth)[k];
    os << "\n";
  }
  for (Eigen::Index k = kParams; k < s.delta_params.size(); ++k) {  // extension parameters (dimensionless)
    os << "  " << std::left << std::setw(6) << s.parameter_names[static_cast<std::size_t>(k)] << std::right
       << std::scientific << std::setprecision(3) << std::setw(12) << s.delta_params[k];
    if (s.has_std_dev) os << std::setw(11) << s.std_dev_params[k];
    os << std::fixed << "\n";
  }
  return os.str();
}

std::string IdentificationSummary::BriefReport() const {
  std::ostringstream os;
  os << (converged ? "CONVERGED" : "NOT CONVERGED") << " after " << iterations << " iteration(s): "
     << termination << "; " << n_poses << " poses, " << rejected.size() << " rejected, model " << model << ", cond "
     << std::setprecision(3) << condition_number;
  if (!history.empty())
    os << ", mean pose error " << history.front().mean_position_mm << " -> " << history.back().mean_position_mm
       << " mm";
  if (model_check.available)
    os << ", chi2/dof " << model_check.chi2_per_dof << (model_check.adequate ? " (adequate)" : " (INADEQUATE)");
  return os.str();
}

std::string IdentificationSummary::FullReport() const {
  std::ostringstream os;
  const int used = history.empty() ? 0 : history.back().poses_used;
  const int np = static_cast<int>(parameter_names.size());
  os << "Stewart platform identification — dimensionless error model (paper §2–3)\n";
  os << "=========================================================================\n";
  os << "Model            : " << (dimensionless ? "dimensionless, Eq. 2-14 (lengths / r_a)" : "dimensional (mm, rad)")
     << "; error model '" << model << "' (" << np << " parameters)\n";
  os << std::fixed << std::setprecision(4);
  os << "r_a              : " << r_a << " mm (least-squares circle through A_i, §2)\n";
  os << "Poses            : " << n_poses << " given, " << used << " used, " << rejected.size()
     << " rejected as outliers (" << np << " unknowns, 6 equations each; >= 7 needed)\n";
  os << "Estimator        : ";
  if (robust == RobustLoss::None) os << "least squares (no robust weighting)";
  else
    os << "IRLS with " << toString(robust) << " loss, robust scale s = " << std::setprecision(3) << robust_scale
       << " (median |e|/2.313), then chi2(6) rejection above " << rejection_chi2;
  if (!robust_note.empty()) os << " (" << robust_note << ")";
  if (prior_sigma_mm > 0) os << "; MAP with prior sigma " << prior_sigma_mm << " mm about nominal";
  os << "\n" << std::scientific << std::setprecision(3);
  os << "Stacked model    : " << 6 * used << " x " << np << " (Eq. 13), rank " << rank
     << ", cond(J_Sr^-1 J_Pr) = " << condition_number << "\n";
  if (singular_values.size())
    os << "Singular values  : max " << singular_values[0] << ", min " << singular_values[singular_values.size() - 1]
       << "\n";
  os << "Termination      : " << (converged ? "converged" : "NOT converged") << " — " << termination << "\n";
  os << "Iterations       : " << iterations << " compensation(s) (Step 4)\n\n";
  os << "Iteration history (Step 3 identify, Step 4 compensate, Step 5 forward-solve and verify; R = robust IRLS):\n";
  os << "   k   ||dX_r||_2    mean dP mm   max dP mm   mean dPhi deg  max dPhi deg   ||d_zeta|| mm\n";
  for (const auto& h : history) {
    os << std::setw(4) << h.iteration << (h.robust ? "R " : "  ") << std::scientific << std::setprecision(3)
       << h.residual_norm << "   " << h.mean_position_mm << "   " << h.max_position_mm << "   "
       << h.mean_orientation_deg << "      " << h.max_orientation_deg << "     " << h.step_norm_mm << "\n";
  }
  os << "\nIdentified parameter errors d_zeta = d_zeta_r * r_a (Eq. 14), mm, order of Eq. 11:\n";
  os << std::fixed << std::setprecision(5);
  for (int i = 0; i < kLegs; ++i) {
    os << "  leg " << i + 1 << ":";
    for (int j = 0; j < kParamsPerLeg; ++j) {
      const int p = kParamsPerLeg * i + j;
      os << "  " << parameterName(p) << " " << std::showpos << delta_zeta[p] << std::noshowpos;
      if (has_std_dev) os << " (±" << std_dev[p] << ")";
    }
    os << "\n";
  }
  if (np > kParams) {
    os << "  extension (dimensionless):";
    for (int k = kParams; k < np; ++k) {
      os << "  " << parameter_names[static_cast<std::size_t>(k)] << " " << std::showpos << std::scientific
         << std::setprecision(3) << delta_params[k] << std::noshowpos;
      if (has_std_dev) os << " (±" << std_dev_params[k] << ")";
    }
    os << std::fixed << "\n";
  }
  os << "\nModel check (chi2 of the sigma-normalised residuals after the fit):\n";
  if (model_check.available) {
    os << std::setprecision(3) << "  chi2/dof " << model_check.chi2_per_dof << " (chi2 " << model_check.chi2
       << ", dof " << model_check.dof << "), p-value " << std::scientific << model_check.p_value << std::fixed
       << " -> " << (model_check.adequate ? "adequate" : "NOT adequate") << "\n";
    if (!model_check.largest_systematic.empty())
      os << "  largest systematic: " << model_check.largest_systematic << " (explains "
         << std::lround(100 * model_check.systematic_share) << " % of the excess chi2; try --model paper+scale)\n";
    if (covariance_scale > 1)
      os << "  parameter standard deviations with the measurement covariances x " << covariance_scale
         << " (chi2/dof > 1: an error per pose that the frames' scatter does not show)\n";
  }
  os << "  " << model_check.note << "\n";
  os << "\nObservability (" << (model_check.available ? "whitened" : "plain") << " stacked model, r-units): O1 = "
     << std::scientific << std::setprecision(3) << observability.O1 << "\n";
  for (const auto& w : observability.weakest) os << "  weakest: " << w << "\n";
  os << "  correlations |r| > 0.95: " << observability.correlations.size() << "\n";
  for (std::size_t k = 0; k < observability.correlations.size() && k < 10; ++k)
    os << std::fixed << std::setprecision(3) << "    " << observability.correlations[k].a << " ~ "
       << observability.correlations[k].b << "  r = " << observability.correlations[k].r << "\n";
  if (!sample_residuals.empty()) {
    os << "\nPer-sample residuals (index into the samples; |e|/sqrt6 in sigma units"
       << (model_check.available ? "" : " of the robust scale") << ", chi2 in units of the robust scale):\n";
    os << "  index   |e|/sqrt6        chi2   weight  reason\n";
    for (const auto& r : sample_residuals)
      os << std::fixed << std::setw(7) << r.index << std::setprecision(3) << std::setw(12) << r.normalised
         << std::setw(12) << r.chi2 << std::setw(9) << r.weight << "  " << (r.reason.empty() ? "ok" : r.reason)
         << "\n";
  }
  if (!excluded.empty()) {
    os << "\nExcluded samples:\n";
    for (const auto& e : excluded) os << "  " << e << "\n";
  }
  return os.str();
}

}  // namespace stewart
