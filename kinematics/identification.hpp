// Identification of the 42 geometric parameter errors δζ (§2–3).
//
// §3 Steps 3–5, iterated (k = 0, 1, …):
//   3. For every sample j, forward-solve the actuator readings q_j with the
//      current parameters ζ_k to get X_j^k, and form the pose error
//      δX_rj = [(t_meas − t_k)/r_a; θ_meas − θ_k] (Eq. 10). Stack the
//      dimensionless error model J_Sr⁻¹·J_Pr of every pose (Eq. 12–13) and
//      solve the least-squares problem for δζ_r by SVD.
//   4. Compensate: ζ_{k+1} = ζ_k + δζ_r·r_a (Eq. 14).
//   5. Verify: forward-solve again with ζ_{k+1}; stop when ‖δX_r‖₂ ≤ ε, when
//      the residual no longer changes, or after the maximum number of
//      iterations.
// r_a is that of the nominal geometry and stays fixed during the iteration.
//
// Beyond the paper (a real rig, issue K2):
//  - robust estimation (on by default): the iteration starts as iteratively
//    reweighted least squares — each sample weighted by Huber's or Cauchy's
//    function of its σ-normalised pose residual, the scale estimated robustly
//    from the median residual — then samples whose χ² (6 dof, in units of that
//    scale) exceeds the (1 − α/n) quantile are rejected, and the iteration
//    finishes as plain (weighted) least squares on the accepted samples;
//  - a model check: χ²/dof of the normalised residuals after the fit and its
//    p-value; when the residuals are significantly larger than the noise, the
//    extension (error_model.hpp) that explains most of the excess is named;
//  - other error models than the paper's 42 parameters (options.model);
//  - priors (MAP): each parameter ~ N(nominal, σ_prior²), appended to Eq. 13 as
//    pseudo-observations (Levenberg–Marquardt-style regularisation towards the
//    nominal, which keeps weakly observed combinations near it);
//  - an observability report: singular values, O1 index (Borm & Menq), the
//    weakest parameter combinations in words and correlations above 0.95.
#pragma once

#include "kinematics/error_model.hpp"
#include "kinematics/forward_kinematics.hpp"
#include "kinematics/least_squares.hpp"
#include "kinematics/robust_loss.hpp"

#include <string>
#include <vector>

namespace stewart {

/// One measurement: actuator readings and the measured pose of {A} in {B}.
struct Sample {
  LegVector q = LegVector::Zero();
  Pose measured;
  /// Optional 6×6 covariance of the measured pose, order [x y z α β γ], in mm² / rad².
  bool has_covariance = false;
  Mat6 covariance = Mat6::Identity();
};

struct IdentificationOptions {
  int max_iterations = 10;   ///< §3: "the maximum iteration number is 10"
  double epsilon = 1e-16;    ///< §3: stop when ‖δX_r‖₂ ≤ ε
  /// Stop when the residual changes by less than this fraction between two
  /// iterations, or the last step ‖δζ_r‖ was below step_tolerance: with
  /// measurement noise ε is never reached and the residual settles instead.
  /// It settles at the FK solver's round-off: in a live run with 10 poses it
  /// wandered by 1–3e-9 relative for four iterations (4.79183855e-05 ± 1.4e-13),
  /// so a tolerance of 1e-9 could use up the 10 iterations on a settled residual
  /// and report "not converged". 1e-6: changing by less than a millionth.
  double stationary_tolerance = 1e-6;
  double step_tolerance = 1e-13;
  /// Singular values below rank_rcond·σ_max are dropped (truncated SVD).
  double rank_rcond = 1e-10;
  /// true: the dimensionless model of §2 (Eq. 2–14). false: the same problem
  /// in plain mm / rad, for comparison.
  bool dimensionless = true;
  /// Weight each pose by the inverse of its measured covariance (samples
  /// without one use the σ below). Off: ordinary least squares, as the paper.
  bool weight_by_covariance = false;
  /// Measurement σ for the parameter standard deviations (and as default
  /// weights). Zero: no standard deviations unless samples carry covariances.
  double sigma_position_mm = 0;
  double sigma_orientation_rad = 0;
  /// Fewest usable poses; 7 is the mathematical minimum of §2 (42 unknowns, 6 per pose).
  int min_poses = 7;
  FkOptions fk;

  /// Error model (error_model.hpp): "paper" (the 42 parameters of Eq. 11, the
  /// reference) or "paper+scale" (+ k_i, leg length = S_i + q_i·(1 + k_i)).
  std::string model = "paper";
  /// Robust estimation; None reproduces the paper's plain least squares.
  RobustLoss robust = RobustLoss::Huber;
  /// Threshold c of the loss on u = |e|/s, where |e| of a good sample follows a χ
  /// distribution with 6 dof: 3.55 is its 95 % point (Huber: w = min(1, c/u);
  /// Cauchy: w = 1/(1 + (u/c)²)).
  double robust_threshold = 3.55;
  int robust_max_iterations = 20;
  /// Robust weighting and rejection need redundancy: with 6n equations and p
  /// unknowns the residuals of a good fit shrink by the leverage p/6n and an
  /// outlier hides in the fit. Below 6n ≥ robust_min_redundancy·p (2: 14 poses
  /// for the paper's model) the fit stays plain least squares and says so.
  double robust_min_redundancy = 2.0;
  /// Final rejection: a sample is rejected when (|e|/s)² exceeds the χ²(6)
  /// quantile 1 − α/n, so that a clean dataset of n samples loses a good sample
  /// with probability about α.
  double rejection_alpha = 0.01;
  /// Model check: the model is inadequate when the p-value of the final χ² is
  /// below this (needs measurement σ: sigma_* or the samples' covariances).
  double model_check_alpha = 0.001;
  /// Priors (MAP): σ (mm) of every length parameter about its nominal value,
  /// e.g. the manufacturing tolerance; 0 = no prior (the paper). Needs σ of the
  /// measurements (sigma_* or covariances) to weigh the prior against the data.
  double prior_sigma_mm = 0;
  /// σ of every dimensionless parameter (k_i) about nominal when priors are on.
  double prior_sigma_scale = 0.01;
  /// When the model check finds χ²/dof > 1, the measurements' covariances are taken to be χ²/dof times too
  /// small (a per-pose error the frames' scatter does not show, e.g. the detector's fixed centre error at each
  /// pose) and the parameter covariance is computed with them so inflated (the Birge ratio; the prior keeps its
  /// σ). The estimate does not change. false: the covariance as the measurements claim it.
  bool scale_covariance_by_chi2 = true;
};

/// One sample in the robust fit.
struct SampleResidual {
  int index = 0;            ///< position in the samples given to identify()
  double normalised = 0;    ///< RMS of the 6 whitened residual components |W·δX_r|/√6 (≈ 1: at the noise)
  double chi2 = 0;          ///< (|W·δX_r| / s)², s the robust scale: the rejection statistic, ~χ²(6)
  double weight = 1;        ///< final robust weight (0 rejected)
  bool rejected = false;
  std::string reason;       ///< why it was rejected (empty otherwise)
};

/// Residual test after the fit (issue K2 item 2).
struct ModelCheck {
  bool available = false;   ///< false without measurement σ
  std::string note;         ///< why not available, or what the verdict means
  double chi2 = 0, dof = 0, chi2_per_dof = 0, p_value = 1;
  bool adequate = true;
  /// Label of the extension whose parameters explain most of the excess χ²
  /// (e.g. "leg scale"), empty when none does significantly.
  std::string largest_systematic;
  double systematic_share = 0;   ///< fraction of the excess χ² − dof it explains
  double systematic_p_value = 1; ///< of its χ² drop (dof = its parameter count)
};

struct ParameterCorrelation {
  std::string a, b;
  double r = 0;
};

/// Observability of the parameters from the poses used (Borm & Menq; Nahvi & Hollerbach).
struct Observability {
  Eigen::VectorXd singular_values;   ///< of the whitened (or plain) stacked model, r-units
  double O1 = 0;                     ///< (σ_1·…·σ_p)^(1/p) / √n
  std::vector<std::string> weakest;  ///< the least observed combinations, in words
  std::vector<ParameterCorrelation> correlations;  ///< |r| > 0.95 (data only, without prior)
};

struct IterationRecord {
  int iteration = 0;            ///< k: parameters after k compensations
  bool robust = false;          ///< an IRLS iteration (before the final rejection)
  double residual_norm = 0;     ///< ‖δX_r‖₂ over all poses (dimensionless; mm/rad when not)
  double mean_position_mm = 0, max_position_mm = 0;        ///< dP (Eq. 20) over poses
  double mean_orientation_deg = 0, max_orientation_deg = 0; ///< dΦ (Eq. 20) over poses
  double step_norm_mm = 0;      ///< ‖δζ‖ applied after this iteration (0 for the last)
  int poses_used = 0;
};

struct IdentificationSummary {
  bool converged = false;
  std::string termination;     ///< why the iteration stopped, or why it failed
  int iterations = 0;          ///< compensations applied (Step 4 count)
  bool dimensionless = true;
  double r_a = 0;
  Geometry nominal, identified;
  Vec42 delta_zeta = Vec42::Zero();  ///< identified − nominal (mm), Eq. 11 order
  bool has_std_dev = false;
  Vec42 std_dev = Vec42::Zero();     ///< per-parameter standard deviation (mm)
  Eigen::VectorXd singular_values;   ///< of the (unweighted) stacked model at the solution
  int rank = 0;
  double condition_number = 0;       ///< cond(J_Sr⁻¹·J_Pr stacked), Eq. 13
  std::vector<IterationRecord> history;
  std::vector<std::string> excluded; ///< samples left out, with the reason
  int n_poses = 0;

  std::string model = "paper";                ///< the error model identified
  std::vector<std::string> parameter_names;   ///< of delta_params
  Eigen::VectorXd delta_params, std_dev_params;  ///< all parameters of the model (mm or dimensionless)
  /// Covariance of delta_params (mm², mm and dimensionless), first order, with the prior; empty without
  /// std_dev (no measurement σ or rank deficient).
  Eigen::MatrixXd covariance_params;
  /// Factor the measurements' covariances were inflated by for covariance_params and std_dev
  /// (IdentificationOptions::scale_covariance_by_chi2): max(1, χ²/dof) of the model check, else 1.
  double covariance_scale = 1;
  RobustLoss robust = RobustLoss::None;   ///< the loss used (None when there were too few poses for it)
  std::string robust_note;          ///< why robust estimation was not used although asked for
  double robust_scale = 0;          ///< s: robust scale of |W·δX_r| per component (σ units when σ known)
  double rejection_chi2 = 0;        ///< χ²(6) threshold of the final rejection
  std::vector<int> rejected;        ///< indices into the samples of rejected ones
  std::vector<SampleResidual> sample_residuals;  ///< every sample given (NaN ones flagged as rejected)
  double prior_sigma_mm = 0;
  ModelCheck model_check;
  Observability observability;

  /// Text report citing the paper's steps and equations (Ceres style).
  std::string FullReport() const;
  std::string BriefReport() const;
};

/// Per-call buffers (the "Data" for identification); reuse across calls to
/// avoid re-allocating.
struct IdentificationWorkspace {
  Eigen::MatrixXd A, A_plain, A_white, N;
  Eigen::VectorXd b, b_white;
  Eigen::MatrixXd G;
  std::vector<Mat6> W;
  std::vector<double> d, w;
  std::vector<Pose> current;
  std::vector<char> usable;
  FkWorkspace fk;
  SvdSolve svd;
};

IdentificationSummary identify(const Geometry& nominal, const std::vector<Sample>& samples,
                               const IdentificationOptions& opt, IdentificationWorkspace& ws);
IdentificationSummary identify(const Geometry& nominal, const std::vector<Sample>& samples,
                               const IdentificationOptions& opt = {});

/// Whitening W of a sample's pose error δX_r (W·C_r·Wᵀ = I; C_r the covariance of
/// δX_r at `scale`, from the sample's covariance or opt's σ), or identity.
Mat6 sampleWhitening(const Sample& s, const IdentificationOptions& opt, double scale);

/// Table 3 of the paper: identified parameter errors (mm) per leg, with the
/// true ones and the difference when `truth` is given (simulation); the
/// parameters of an extended model follow (k_i dimensionless).
std::string formatTable3(const IdentificationSummary& s, const Vec42* truth = nullptr);

/// Stacked error model (Eq. 13) of a pose set at scale r_a (r_a = 1 gives the
/// dimensional model in mm / rad). Poses whose J_Sr is singular give zero rows.
Eigen::MatrixXd stackedErrorModel(const Geometry& g, const std::vector<Pose>& poses, double r_a);

}  // namespace stewart
