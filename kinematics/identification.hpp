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
#pragma once

#include "kinematics/forward_kinematics.hpp"
#include "kinematics/least_squares.hpp"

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
};

struct IterationRecord {
  int iteration = 0;            ///< k: parameters after k compensations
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

  /// Text report citing the paper's steps and equations (Ceres style).
  std::string FullReport() const;
  std::string BriefReport() const;
};

/// Per-call buffers (the "Data" for identification); reuse across calls to
/// avoid re-allocating.
struct IdentificationWorkspace {
  Eigen::MatrixXd A, A_plain;
  Eigen::VectorXd b;
  std::vector<Pose> current;
  std::vector<char> usable;
  FkWorkspace fk;
  SvdSolve svd;
};

IdentificationSummary identify(const Geometry& nominal, const std::vector<Sample>& samples,
                               const IdentificationOptions& opt, IdentificationWorkspace& ws);
IdentificationSummary identify(const Geometry& nominal, const std::vector<Sample>& samples,
                               const IdentificationOptions& opt = {});

/// Table 3 of the paper: identified parameter errors (mm) per leg, with the
/// true ones and the difference when `truth` is given (simulation).
std::string formatTable3(const IdentificationSummary& s, const Vec42* truth = nullptr);

/// Stacked error model (Eq. 13) of a pose set at scale r_a (r_a = 1 gives the
/// dimensional model in mm / rad). Poses whose J_Sr is singular give zero rows.
Eigen::MatrixXd stackedErrorModel(const Geometry& g, const std::vector<Pose>& poses, double r_a);

}  // namespace stewart
