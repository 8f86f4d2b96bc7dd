// Diagnostics of a finished identification (issue K2 items 2 and 4): the
// residual test of the model and the observability of its parameters.
#pragma once

#include "kinematics/error_model.hpp"
#include "kinematics/identification.hpp"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace stewart {

/// A candidate extension: its label and its whitened columns at the solution.
struct ExtensionColumns {
  std::string label;
  Eigen::MatrixXd C;
};

/// χ² test of the whitened residuals b_w of the model A_w (rows of the accepted
/// samples, σ units) with p_eff effective parameters: χ²/dof, p-value,
/// adequate (p ≥ alpha) and, when inadequate, the candidate extension whose
/// columns lower χ² the most (if that drop is itself significant at alpha and
/// explains at least 30 % of the excess χ² − dof).
ModelCheck checkModel(const Eigen::MatrixXd& A_w, const Eigen::VectorXd& b_w, double p_eff,
                      const std::vector<ExtensionColumns>& candidates, double alpha);

/// Singular values, O1 = (σ_1…σ_p)^(1/p)/√n_poses, the three weakest combinations
/// in words and the correlations above 0.95 of the stacked model A (r-units).
/// With `whitened` (A in σ units) each weak combination gets its standard
/// deviation in mm (× scale).
Observability observability(const Eigen::MatrixXd& A, int n_poses, const ErrorModel& model, double scale,
                            bool whitened);

}  // namespace stewart
