#include "kinematics/model_check.hpp"

#include "kinematics/chi2.hpp"
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

namespace stewart {

namespace {

Eigen::MatrixXd normalMatrix(const Eigen::MatrixXd& A) {
  Eigen::MatrixXd N = Eigen::MatrixXd::Zero(A.cols(), A.cols());
  N.selfadjointView<Eigen::Lower>().rankUpdate(A.transpose());
  return N.selfadjointView<Eigen::Lower>();
}

/// min |b − A·x|² by the normal equations (cheap; the residual is what matters here).
double residualChi2(const Eigen::MatrixXd& A, const Eigen::VectorXd& b) {
  const Eigen::VectorXd Atb = A.transpose() * b;
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(normalMatrix(A));
  return std::max(0.0, b.squaredNorm() - Atb.dot(ldlt.solve(Atb)));
}

/// "+0.71*B1.z -0.70*S1": the largest components of a unit parameter combination.
std::string describeCombination(const Eigen::VectorXd& v, const ErrorModel& model) {
  std::vector<int> idx(static_cast<std::size_t>(v.size()));
  for (int k = 0; k < v.size(); ++k) idx[static_cast<std::size_t>(k)] = k;
  std::sort(idx.begin(), idx.end(), [&](int a, int b) { return std::abs(v[a]) > std::abs(v[b]); });
  const double sign = v[idx[0]] < 0 ? -1 : 1;
  std::ostringstream os;
  os << std::fixed << std::setprecision(2);
  double covered = 0;
  for (std::size_t k = 0; k < idx.size() && k < 5; ++k) {
    const double c = sign * v[idx[k]];
    if (k > 0 && (std::abs(c) < 0.2 || covered > 0.9)) break;
    os << (k ? " " : "") << (c < 0 ? "-" : "+") << std::abs(c) << "*" << model.parameterName(idx[k]);
    covered += c * c;
  }
  return os.str();
}

}  // namespace

ModelCheck checkModel(const Eigen::MatrixXd& A_w, const Eigen::VectorXd& b_w, double p_eff,
                      const std::vector<ExtensionColumns>& candidates, double alpha) {
  ModelCheck mc;
  mc.available = true;
  mc.chi2 = b_w.squaredNorm();
  mc.dof = static_cast<double>(b_w.size()) - p_eff;
  if (!(mc.dof > 0)) {
    mc.available = false;
    mc.note = "no degrees of freedom left for a residual test";
    return mc;
  }
  mc.chi2_per_dof = mc.chi2 / mc.dof;
  mc.p_value = chi2UpperTail(mc.chi2, mc.dof);
  mc.adequate = mc.p_value >= alpha;
  if (mc.adequate) {
    mc.note = "residuals consistent with the measurement noise";
    return mc;
  }
  mc.note = "residuals significantly larger than the measurement noise";
  const double base = residualChi2(A_w, b_w), excess = base - mc.dof;
  double best = 0;
  for (const ExtensionColumns& c : candidates) {
    Eigen::MatrixXd AC(A_w.rows(), A_w.cols() + c.C.cols());
    AC << A_w, c.C;
    const double drop = base - residualChi2(AC, b_w);
    const double p = chi2UpperTail(drop, static_cast<double>(c.C.cols()));
    if (drop > best && p < alpha && drop >= 0.3 * excess) {
      best = drop;
      mc.largest_systematic = c.label;
      mc.systematic_share = excess > 0 ? std::min(1.0, drop / excess) : 0.0;
      mc.systematic_p_value = p;
    }
  }
  if (!mc.largest_systematic.empty())
    mc.note += "; '" + mc.largest_systematic + "' explains " +
               std::to_string(static_cast<int>(std::lround(100 * mc.systematic_share))) + " % of the excess";
  else if (!candidates.empty())
    mc.note += "; no candidate extension explains it (outliers left, or wrong sigmas?)";
  return mc;
}

Observability observability(const Eigen::MatrixXd& A, int n_poses, const ErrorModel& model, double scale,
                            bool whitened) {
  Observability o;
  // Singular values and right singular vectors of A from the eigen-decomposition of AᵀA (ascending).
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(normalMatrix(A));
  const Eigen::Index p = A.cols();
  if (p == 0 || n_poses <= 0 || eig.info() != Eigen::Success) return o;
  o.singular_values = eig.eigenvalues().reverse().cwiseMax(0.0).cwiseSqrt();
  const Eigen::MatrixXd V = eig.eigenvectors().rowwise().reverse();
  struct {
    const Eigen::VectorXd& singular_values;
    const Eigen::MatrixXd& V;
    int rank;
  } s{o.singular_values, V, 0};
  for (Eigen::Index k = 0; k < p; ++k) s.rank += o.singular_values[k] > 1e-10 * o.singular_values[0];
  double logsum = 0;
  for (Eigen::Index k = 0; k < p; ++k) logsum += std::log(std::max(s.singular_values[k], 1e-300));
  o.O1 = std::exp(logsum / static_cast<double>(p)) / std::sqrt(static_cast<double>(n_poses));
  for (Eigen::Index k = p - 1; k >= std::max<Eigen::Index>(0, p - 3); --k) {
    std::ostringstream os;
    os << std::scientific << std::setprecision(2) << "sigma " << s.singular_values[k] << ": "
       << describeCombination(s.V.col(k), model);
    if (whitened && s.singular_values[k] > 0)
      os << std::fixed << std::setprecision(4) << "  (determined to +/- " << scale / s.singular_values[k]
         << " mm, 1 sigma)";
    o.weakest.push_back(os.str());
  }
  if (s.rank < static_cast<int>(p)) return o;
  const Eigen::MatrixXd C = s.V * s.singular_values.cwiseInverse().cwiseAbs2().asDiagonal() * s.V.transpose();
  for (Eigen::Index a = 0; a < p; ++a)
    for (Eigen::Index b = a + 1; b < p; ++b) {
      const double r = C(a, b) / std::sqrt(C(a, a) * C(b, b));
      if (std::abs(r) > 0.95)
        o.correlations.push_back({model.parameterName(static_cast<int>(a)), model.parameterName(static_cast<int>(b)), r});
    }
  std::sort(o.correlations.begin(), o.correlations.end(),
            [](const ParameterCorrelation& x, const ParameterCorrelation& y) { return std::abs(x.r) > std::abs(y.r); });
  return o;
}

}  // namespace stewart
