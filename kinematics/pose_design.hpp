// Optimal measurement pose sets (issue K2 item 5): choose M of N
// workspace-checked candidate poses so that the identified parameters — and
// through them the compensated poses — are as well determined as possible.
//
// The information of a pose set is M = Σ_j G_jᵀ·W_jᵀ·W_j·G_j, with G_j the
// error model J_Sr⁻¹·J_Pr of pose j at the nominal geometry (Eq. 12) and W_j
// the whitening of its measurement noise. Criteria:
//  - D-optimal: maximise log det M (the volume of the parameter confidence
//    ellipsoid shrinks), greedy from an empty set, then sequential exchange;
//  - I-optimal: minimise trace(Q·M⁻¹), Q = Σ_x G_x,tᵀ·G_x,t over the accuracy
//    grid (position rows; orientation optional): the mean predicted variance of
//    the compensated position over the workspace (what true accuracy's dP
//    measures); started from the D-optimal set.
#pragma once

#include "kinematics/error_model.hpp"
#include "kinematics/pose.hpp"
#include "kinematics/pose_set.hpp"

#include <string>
#include <vector>

namespace stewart {

enum class DesignCriterion { DOptimal, IOptimal };
const char* toString(DesignCriterion c);

struct PoseDesignOptions {
  DesignCriterion criterion = DesignCriterion::IOptimal;
  std::string model = "paper";
  double sigma_mm = 0.015;                       ///< measurement σ per position axis
  double sigma_rad = 0.005 * M_PI / 180.0;       ///< per angle
  /// Exchange passes over the chosen poses; the exchange stops earlier when a
  /// whole pass swaps nothing (no single exchange improves the criterion).
  int exchange_passes = 100;
  /// Prior of the identification (IdentificationOptions::prior_sigma_mm): the
  /// information becomes M + Σ_prior⁻¹, so the design does not spend poses on
  /// directions the prior already holds. 0: no prior.
  double prior_sigma_mm = 0;
  double prior_sigma_scale = 0.01;               ///< σ of each dimensionless parameter (k_i)
  /// I-optimal: weight of the orientation variance (mm per rad, e.g. r_a to count a
  /// rotation by its displacement at the platform joints); 0: position only, as dP.
  double orientation_weight_mm = 0;
};

/// Predicted accuracy of a pose set: RMS over the grid of the compensated pose's
/// standard deviation (first order, from the parameter covariance M⁻¹).
struct DesignQuality {
  int poses = 0;
  double log_det = 0;            ///< log det M (whitened, r-units)
  double condition_number = 0;   ///< of the stacked, unweighted error model (Eq. 13)
  double O1 = 0;                 ///< observability index of the whitened model
  double predicted_rms_mm = 0, predicted_rms_deg = 0;
  std::string failure;           ///< non-empty when M is singular (too few or degenerate poses)
};

struct PoseDesign {
  std::vector<int> chosen;       ///< indices into the candidates
  DesignQuality quality;
  int exchange_passes = 0;       ///< passes run (the last one swapped nothing unless the limit was hit)
  int swaps = 0;                 ///< exchanges made in all
};

/// Candidate poses: the 3×3×3 position × 3×3×3 orientation nodes (−, 0, +) of
/// the spec's box scaled by `box_scale`, plus n_halton Halton poses in it, all
/// inside the workspace (extreme poses carry the most information).
std::vector<Pose> designCandidates(const Geometry& g, const PoseSetSpec& spec, int n_halton, double box_scale = 1.0);

DesignQuality evaluatePoseSet(const Geometry& g, const std::vector<Pose>& poses, const std::vector<Pose>& grid,
                              const PoseDesignOptions& opt = {});

PoseDesign optimisePoseSet(const Geometry& g, const std::vector<Pose>& candidates, int m,
                           const std::vector<Pose>& grid, const PoseDesignOptions& opt = {});

}  // namespace stewart
