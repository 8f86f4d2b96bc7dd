#include "kinematics/pose_design.hpp"

#include "kinematics/inverse_kinematics.hpp"
#include "kinematics/least_squares.hpp"

#include <Eigen/Cholesky>

#include <cmath>
#include <limits>

namespace stewart {

const char* toString(DesignCriterion c) { return c == DesignCriterion::DOptimal ? "D-optimal" : "I-optimal"; }

namespace {

using Mat = Eigen::MatrixXd;

/// Error model of each pose at the nominal geometry, dimensionless (Eq. 12);
/// `whiten` multiplies rows by 1/σ_r. Singular poses give zero blocks.
std::vector<Mat> poseModels(const Geometry& g, const ErrorModel& model, const std::vector<Pose>& poses,
                            const PoseDesignOptions& opt, bool whiten) {
  const double r_a = g.r_a();
  Vec6 w;
  w << Vec3::Constant(whiten ? r_a / opt.sigma_mm : 1.0), Vec3::Constant(whiten ? 1.0 / opt.sigma_rad : 1.0);
  std::vector<Mat> out;
  for (const Pose& X : poses) {
    Mat G(6, model.size());
    if (!modelJacobian(model, g, X, inverseKinematics(g, X).q, r_a, G)) G.setZero();
    out.push_back(w.asDiagonal() * G);
  }
  return out;
}

/// Σ_prior⁻¹ in the whitened r-units of poseModels: lengths σ/r_a, scale factors σ_scale.
/// Zero without a prior.
Mat priorInformation(const ErrorModel& model, double r_a, const PoseDesignOptions& opt) {
  const int np = model.size();
  Mat P = Mat::Zero(np, np);
  if (!(opt.prior_sigma_mm > 0)) return P;
  for (int k = 0; k < np; ++k) {
    const double s = model.isLength(k) ? opt.prior_sigma_mm / r_a : opt.prior_sigma_scale;
    P(k, k) = 1.0 / (s * s);
  }
  return P;
}

bool inverse(const Mat& M, Mat& Minv, double* log_det = nullptr) {
  const Eigen::LLT<Mat> llt(M);
  if (llt.info() != Eigen::Success) return false;
  Minv = llt.solve(Mat::Identity(M.rows(), M.cols()));
  if (log_det) *log_det = 2.0 * llt.matrixL().toDenseMatrix().diagonal().array().log().sum();
  return true;
}

/// Gain of adding a pose with whitened model G to information M (inverse Minv):
/// D: log det(I + G·M⁻¹·Gᵀ); I: the decrease of trace(Q·M⁻¹), trace(S⁻¹·G·P·Gᵀ) with P = M⁻¹·Q·M⁻¹.
double gain(const Mat& G, const Mat& Minv, const Mat& P, DesignCriterion c) {
  const Mat GM = G * Minv;
  const Mat S = Mat::Identity(6, 6) + GM * G.transpose();
  const Eigen::LLT<Mat> llt(S);
  if (c == DesignCriterion::DOptimal)
    return 2.0 * llt.matrixL().toDenseMatrix().diagonal().array().log().sum();
  return llt.solve(G * P * G.transpose()).trace();
}

}  // namespace

std::vector<Pose> designCandidates(const Geometry& g, const PoseSetSpec& spec, int n_halton, double box_scale) {
  PoseSetSpec box = spec;
  box.position_half_range *= box_scale;
  box.orientation_half_range *= box_scale;
  box.position_nodes = {3, 3, 3};
  box.orientation_nodes = {3, 3, 3};
  box.position_centre = false;
  box.orientation_centre = false;
  std::vector<Pose> out = gridPoseSet(g, box).poses;
  const PoseSet h = haltonPoseSet(g, box, n_halton);
  out.insert(out.end(), h.poses.begin(), h.poses.end());
  return out;
}

DesignQuality evaluatePoseSet(const Geometry& g, const std::vector<Pose>& poses, const std::vector<Pose>& grid,
                              const PoseDesignOptions& opt) {
  DesignQuality q;
  q.poses = static_cast<int>(poses.size());
  ErrorModel model;
  if (!makeErrorModel(opt.model, model, &q.failure)) return q;
  const std::vector<Mat> Gw = poseModels(g, model, poses, opt, true);
  const int np = model.size();
  Mat A(6 * static_cast<Eigen::Index>(poses.size()), np), Aw(A.rows(), np);
  const std::vector<Mat> Gu = poseModels(g, model, poses, opt, false);
  for (std::size_t j = 0; j < poses.size(); ++j) {
    A.middleRows(6 * static_cast<Eigen::Index>(j), 6) = Gu[j];
    Aw.middleRows(6 * static_cast<Eigen::Index>(j), 6) = Gw[j];
  }
  Mat Minv;
  const Mat M = Aw.transpose() * Aw + priorInformation(model, g.r_a(), opt);
  if ((poses.empty() && !(opt.prior_sigma_mm > 0)) || !inverse(M, Minv, &q.log_det)) {
    q.failure = "the information matrix is singular: too few or degenerate poses";
    return q;
  }
  if (A.rows() >= np) {  // fewer equations than parameters (only possible with a prior): the data alone are singular
    q.condition_number = conditionNumber(A);
    SvdSolve s;
    solveLeastSquares(Aw, Eigen::VectorXd::Zero(Aw.rows()), 1e-12, s);
    q.O1 = std::exp(s.singular_values.array().log().mean()) / std::sqrt(static_cast<double>(poses.size()));
  } else {
    q.condition_number = std::numeric_limits<double>::infinity();
  }
  const double r_a = g.r_a();
  double vp = 0, vo = 0;
  for (const Mat& Gx : poseModels(g, model, grid, opt, false)) {
    const Mat C = Gx * Minv * Gx.transpose();  // covariance of δX_r at x
    vp += C.topLeftCorner<3, 3>().trace() * r_a * r_a;
    vo += C.bottomRightCorner<3, 3>().trace();
  }
  const double ng = std::max<double>(1.0, static_cast<double>(grid.size()));
  q.predicted_rms_mm = std::sqrt(vp / ng);
  q.predicted_rms_deg = rad2deg(std::sqrt(vo / ng));
  return q;
}

PoseDesign optimisePoseSet(const Geometry& g, const std::vector<Pose>& candidates, int m,
                           const std::vector<Pose>& grid, const PoseDesignOptions& opt) {
  PoseDesign d;
  ErrorModel model;
  if (!makeErrorModel(opt.model, model, &d.quality.failure)) return d;
  const int np = model.size();
  const int n = static_cast<int>(candidates.size());
  if (m < 1 || m > n) {
    d.quality.failure = "need 1 <= poses <= candidates (" + std::to_string(n) + ")";
    return d;
  }
  const std::vector<Mat> G = poseModels(g, model, candidates, opt, true);
  Mat Q = Mat::Zero(np, np);
  for (const Mat& Gx : poseModels(g, model, grid, opt, false)) {  // position rows: what dP measures
    Q.noalias() += Gx.topRows(3).transpose() * Gx.topRows(3);
    if (opt.orientation_weight_mm > 0) {
      const double w = opt.orientation_weight_mm / g.r_a();
      Q.noalias() += w * w * Gx.bottomRows(3).transpose() * Gx.bottomRows(3);
    }
  }
  double avg = 0;
  for (const Mat& Gj : G) avg += Gj.squaredNorm();
  const double ridge = 1e-8 * avg / std::max(1, n) / np;  // keeps M invertible while it has < 7 poses
  Mat M = opt.prior_sigma_mm > 0 ? priorInformation(model, g.r_a(), opt) : Mat(ridge * Mat::Identity(np, np));
  Mat Minv;
  std::vector<char> in(static_cast<std::size_t>(n), 0);
  const Mat none;
  // Greedy D-optimal start.
  for (int step = 0; step < m; ++step) {
    inverse(M, Minv);
    int best = -1;
    double bg = -std::numeric_limits<double>::infinity();
    for (int j = 0; j < n; ++j) {
      if (in[static_cast<std::size_t>(j)]) continue;
      const double v = gain(G[static_cast<std::size_t>(j)], Minv, none, DesignCriterion::DOptimal);
      if (v > bg) {
        bg = v;
        best = j;
      }
    }
    in[static_cast<std::size_t>(best)] = 1;
    d.chosen.push_back(best);
    M.noalias() += G[static_cast<std::size_t>(best)].transpose() * G[static_cast<std::size_t>(best)];
  }
  // Sequential exchange with the chosen criterion: take one pose out, put the best candidate in.
  for (int pass = 0; pass < opt.exchange_passes; ++pass) {
    int swaps = 0;
    ++d.exchange_passes;
    for (int& c : d.chosen) {
      const Mat& Gc = G[static_cast<std::size_t>(c)];
      const Mat Mminus = M - Gc.transpose() * Gc;
      Mat Mi;
      if (!inverse(Mminus, Mi)) continue;
      const Mat P = opt.criterion == DesignCriterion::IOptimal ? Mat(Mi * Q * Mi) : Mat();
      const double keep = gain(Gc, Mi, P, opt.criterion);
      int best = c;
      double bg = keep * (1 + 1e-9);
      for (int j = 0; j < n; ++j) {
        if (in[static_cast<std::size_t>(j)]) continue;
        const double v = gain(G[static_cast<std::size_t>(j)], Mi, P, opt.criterion);
        if (v > bg) {
          bg = v;
          best = j;
        }
      }
      if (best != c) {
        in[static_cast<std::size_t>(c)] = 0;
        in[static_cast<std::size_t>(best)] = 1;
        c = best;
        M = Mminus + G[static_cast<std::size_t>(best)].transpose() * G[static_cast<std::size_t>(best)];
        ++swaps;
      }
    }
    d.swaps += swaps;
    if (swaps == 0) break;
  }
  std::vector<Pose> chosen;
  for (int c : d.chosen) chosen.push_back(candidates[static_cast<std::size_t>(c)]);
  d.quality = evaluatePoseSet(g, chosen, grid, opt);
  return d;
}

}  // namespace stewart
