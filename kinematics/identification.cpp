#include "kinematics/identification.hpp"

#include "kinematics/jacobians.hpp"

#include <Eigen/Cholesky>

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

}  // namespace

Eigen::MatrixXd stackedErrorModel(const Geometry& g, const std::vector<Pose>& poses, double r_a) {
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(6 * static_cast<Eigen::Index>(poses.size()), kParams);
  Mat6x42 G;
  for (std::size_t j = 0; j < poses.size(); ++j)
    if (errorModel(g, poses[j], r_a, G)) A.block<6, kParams>(6 * j, 0) = G;
  return A;
}

IdentificationSummary identify(const Geometry& nominal, const std::vector<Sample>& samples,
                               const IdentificationOptions& opt, IdentificationWorkspace& ws) {
  IdentificationSummary sum;
  sum.nominal = nominal;
  sum.identified = nominal;
  sum.dimensionless = opt.dimensionless;
  sum.n_poses = static_cast<int>(samples.size());
  const double r_a = nominal.r_a();
  sum.r_a = r_a;
  const double scale = opt.dimensionless ? r_a : 1.0;  // Eq. 2: lengths / r_a
  const Vec6 D = rowScale(scale);

  const std::string bad = nominal.validate();
  if (!bad.empty()) {
    sum.termination = "nominal geometry is invalid: " + bad;
    return sum;
  }
  const std::size_t n = samples.size();
  ws.current.resize(n);
  ws.usable.assign(n, 1);
  for (std::size_t j = 0; j < n; ++j) {
    const Sample& s = samples[j];
    std::string why;
    if (!s.q.allFinite()) why = "actuator readings contain NaN or inf";
    else if (!s.measured.allFinite()) why = "measured pose contains NaN or inf";
    else if (s.has_covariance && !s.covariance.allFinite()) why = "covariance contains NaN or inf";
    if (!why.empty()) {
      ws.usable[j] = 0;
      sum.excluded.push_back("sample " + std::to_string(j) + ": " + why);
    }
    ws.current[j] = s.measured;  // FK seed: the measured pose is close to the solution
  }

  Geometry zeta = nominal;
  const bool weighted = opt.weight_by_covariance;
  double last_step_r = std::numeric_limits<double>::infinity();
  for (int k = 0;; ++k) {
    // Step 5 (and Step 3's first half): forward-solve every sample with ζ_k.
    int used = 0;
    for (std::size_t j = 0; j < n; ++j) {
      if (!ws.usable[j]) continue;
      const FkResult fk = forwardKinematics(zeta, samples[j].q, ws.current[j], ws.fk, opt.fk);
      if (!fk.ok()) {
        ws.usable[j] = 0;
        sum.excluded.push_back("sample " + std::to_string(j) + ": forward kinematics " + toString(fk.status) +
                               " at iteration " + std::to_string(k) + ": " + fk.reason);
        continue;
      }
      ws.current[j] = fk.pose;
      ++used;
    }
    if (used < opt.min_poses) {
      sum.termination = "only " + std::to_string(used) + " usable poses, at least " +
                        std::to_string(opt.min_poses) + " are needed (42 unknowns, 6 equations per pose)";
      sum.converged = false;
      return sum;
    }
    const Eigen::Index m = 6 * used;
    ws.A.resize(m, kParams);
    ws.b.resize(m);
    if (weighted) ws.A_plain.resize(m, kParams);
    IterationRecord rec;
    rec.iteration = k;
    rec.poses_used = used;
    Mat6x42 G;
    Eigen::Index row = 0;
    double ss = 0;
    for (std::size_t j = 0; j < n; ++j) {
      if (!ws.usable[j]) continue;
      const Vec6 dX = poseDifference(samples[j].measured, ws.current[j]);  // δX (mm, rad)
      const Vec6 dXr = D.asDiagonal() * dX;                                // δX_r (Eq. 10)
      ss += dXr.squaredNorm();
      const double dP = dX.head<3>().norm(), dPhi = rad2deg(dX.tail<3>().norm());  // Eq. 20
      rec.mean_position_mm += dP;
      rec.mean_orientation_deg += dPhi;
      rec.max_position_mm = std::max(rec.max_position_mm, dP);
      rec.max_orientation_deg = std::max(rec.max_orientation_deg, dPhi);
      if (!errorModel(zeta, ws.current[j], scale, G)) {
        sum.termination = "J_Sr is singular at sample " + std::to_string(j) +
                          ": a measurement pose is at a singular configuration";
        return sum;
      }
      if (weighted) {
        const Mat6 W = whitening(samples[j], opt, D);
        ws.A_plain.block<6, kParams>(row, 0) = G;
        ws.A.block<6, kParams>(row, 0) = W * G;
        ws.b.segment<6>(row) = W * dXr;
      } else {
        ws.A.block<6, kParams>(row, 0) = G;
        ws.b.segment<6>(row) = dXr;
      }
      row += 6;
    }
    rec.residual_norm = std::sqrt(ss);
    rec.mean_position_mm /= used;
    rec.mean_orientation_deg /= used;

    // Step 5: stopping rules.
    std::string stop;
    if (rec.residual_norm <= opt.epsilon) {
      stop = "residual ||dX_r|| <= epsilon";
    } else if (k > 0 && last_step_r <= opt.step_tolerance) {
      stop = "last step ||d_zeta_r|| below tolerance (residual at round-off level)";
    } else if (k > 0 && std::abs(sum.history.back().residual_norm - rec.residual_norm) <=
                            opt.stationary_tolerance * sum.history.back().residual_norm) {
      stop = "residual stationary (relative change below tolerance)";
    }
    const bool at_max = k >= opt.max_iterations;

    // Step 3: least squares for δζ_r (Eq. 13) — also at the last iteration,
    // for the singular values and covariance at the solution.
    solveLeastSquares(ws.A, ws.b, opt.rank_rcond, ws.svd);
    sum.singular_values = ws.svd.singular_values;
    sum.rank = ws.svd.rank;
    if (!stop.empty() || at_max) {
      sum.history.push_back(rec);
      sum.converged = !stop.empty();
      sum.termination = stop.empty() ? "maximum number of iterations reached (" + std::to_string(opt.max_iterations) + ")" : stop;
      break;
    }
    // Step 4: compensate, ζ_{k+1} = ζ_k + δζ_r·r_a (Eq. 14).
    const Vec42 step = ws.svd.x * scale;
    rec.step_norm_mm = step.norm();
    last_step_r = ws.svd.x.norm();
    sum.history.push_back(rec);
    zeta = zeta.perturbed(step);
    sum.iterations = k + 1;
  }

  sum.identified = zeta;
  sum.delta_zeta = zeta.parameters() - nominal.parameters();
  // Condition number of the unweighted model (the paper's cond(J_Sr⁻¹·J_Pr)).
  if (weighted) {
    sum.condition_number = conditionNumber(ws.A_plain);
  } else {
    sum.condition_number = ws.svd.condition_number;
  }
  if (sum.rank < kParams) {
    sum.converged = false;
    sum.termination += "; the model is rank deficient (rank " + std::to_string(sum.rank) +
                       " < 42): some parameters are not identifiable from these poses";
  }

  // Parameter covariance (mm²): the weighted system is whitened, so
  // cov(δζ_r) = (AᵀA)⁻¹ = V·Σ⁻²·Vᵀ; for ordinary least squares with a known
  // σ, cov = (AᵀA)⁻¹·Aᵀ·C·A·(AᵀA)⁻¹.
  const bool have_sigma = opt.sigma_position_mm > 0 && opt.sigma_orientation_rad > 0;
  bool all_cov = true;
  for (std::size_t j = 0; j < n; ++j) all_cov = all_cov && (!ws.usable[j] || samples[j].has_covariance);
  if (sum.rank == kParams && (have_sigma || (weighted && all_cov))) {
    const Eigen::VectorXd& s = ws.svd.singular_values;
    const Eigen::MatrixXd AtAinv = ws.svd.V * s.cwiseInverse().cwiseAbs2().asDiagonal() * ws.svd.V.transpose();
    Eigen::MatrixXd cov;
    if (weighted) {
      cov = AtAinv;
    } else {
      Eigen::VectorXd c(ws.A.rows());
      for (Eigen::Index r = 0; r < c.size(); r += 6) {
        c.segment<3>(r).setConstant(std::pow(opt.sigma_position_mm / scale, 2));
        c.segment<3>(r + 3).setConstant(std::pow(opt.sigma_orientation_rad, 2));
      }
      const Eigen::MatrixXd AtCA = ws.A.transpose() * c.asDiagonal() * ws.A;
      cov = AtAinv * AtCA * AtAinv;
    }
    sum.std_dev = cov.diagonal().cwiseSqrt() * scale;
    sum.has_std_dev = true;
  }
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
  return os.str();
}

std::string IdentificationSummary::BriefReport() const {
  std::ostringstream os;
  os << (converged ? "CONVERGED" : "NOT CONVERGED") << " after " << iterations << " iteration(s): "
     << termination << "; " << n_poses << " poses, cond " << std::setprecision(3) << condition_number;
  if (!history.empty())
    os << ", mean pose error " << history.front().mean_position_mm << " -> " << history.back().mean_position_mm
       << " mm";
  return os.str();
}

std::string IdentificationSummary::FullReport() const {
  std::ostringstream os;
  os << "Stewart platform identification — dimensionless error model (paper §2–3)\n";
  os << "=========================================================================\n";
  os << "Model            : " << (dimensionless ? "dimensionless, Eq. 2-14 (lengths / r_a)" : "dimensional (mm, rad)")
     << "\n";
  os << std::fixed << std::setprecision(4);
  os << "r_a              : " << r_a << " mm (least-squares circle through A_i, §2)\n";
  os << "Poses            : " << n_poses << " given, " << (history.empty() ? 0 : history.back().poses_used)
     << " used (42 unknowns, 6 equations each; >= 7 needed)\n";
  os << std::scientific << std::setprecision(3);
  os << "Stacked model    : " << 6 * (history.empty() ? 0 : history.back().poses_used) << " x 42 (Eq. 13), rank "
     << rank << ", cond(J_Sr^-1 J_Pr) = " << condition_number << "\n";
  if (singular_values.size())
    os << "Singular values  : max " << singular_values[0] << ", min " << singular_values[singular_values.size() - 1]
       << "\n";
  os << "Termination      : " << (converged ? "converged" : "NOT converged") << " — " << termination << "\n";
  os << "Iterations       : " << iterations << " compensation(s) (Step 4)\n\n";
  os << "Iteration history (Step 3 identify, Step 4 compensate, Step 5 forward-solve and verify):\n";
  os << "   k   ||dX_r||_2    mean dP mm   max dP mm   mean dPhi deg  max dPhi deg   ||d_zeta|| mm\n";
  for (const auto& h : history) {
    os << std::setw(4) << h.iteration << "  " << std::scientific << std::setprecision(3) << h.residual_norm << "   "
       << h.mean_position_mm << "   " << h.max_position_mm << "   " << h.mean_orientation_deg << "      "
       << h.max_orientation_deg << "     " << h.step_norm_mm << "\n";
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
  if (!excluded.empty()) {
    os << "\nExcluded samples:\n";
    for (const auto& e : excluded) os << "  " << e << "\n";
  }
  return os.str();
}

}  // namespace stewart
