// True accuracy after compensation (issue K2 item 6): the accuracy a platform
// owner sees. Command a pose X; the controller computes the leg readings from
// the identified geometry G, q = IK_G(X) (Eq. 1); the real platform — the true
// geometry T — goes to FK_T(q). The error is dP, dΦ (Eq. 20) between X and
// FK_T(q), over a dense grid of the workspace. Needs a truth: the simulation,
// stewart-sim, or generated datasets.
#pragma once

#include "kinematics/accuracy.hpp"
#include "kinematics/error_model.hpp"
#include "kinematics/pose_set.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace stewart {

/// A dense, workspace-checked grid over the spec's box: 4×4×4 position nodes
/// × (2×2×2 + centre) orientation nodes about home (576 before the workspace
/// check), topped up with Halton poses to at least `min_poses`.
std::vector<Pose> accuracyGrid(const Geometry& g, const PoseSetSpec& spec = {}, int min_poses = 400);

struct TrueAccuracy {
  ErrorStats stats;                 ///< mean / max / RMS, mm and degrees
  std::vector<Pose> commanded;      ///< the grid poses that could be evaluated
  std::vector<PoseError> errors;    ///< per commanded pose
  std::vector<Vec6> difference;     ///< reached − commanded [mm, rad], per pose
  int failures = 0;                 ///< poses where IK or FK failed (left out)
};

/// Command X → q = IK_model(X) → FK_truth(q) → error, for every X of `grid`.
TrueAccuracy trueAccuracy(const Geometry& truth, const Geometry& model, const std::vector<Pose>& grid);

/// The noise floor of the true accuracy: what trueAccuracy of an identified geometry is expected to be when
/// its only error is the identification's own, δp ~ N(0, `covariance`) (the parameter covariance of the
/// identification: the measured poses' covariances through its normal equations, with the prior). At each
/// grid pose X the compensated pose misses by δX = G·δp, G = J_Sr⁻¹·J_Pr of `error_model` at `g` (Eq. 12,
/// mm / rad); `draws` seeded draws of δp give per draw the grid's mean / max / RMS, averaged over the draws.
struct PredictedAccuracy {
  ErrorStats stats;        ///< expected over the draws (n: grid poses used)
  double mean_mm_p10 = 0, mean_mm_p90 = 0;  ///< 10 % / 90 % quantiles of the draws' grid mean dP (one calibration's spread)
  int draws = 0;
  int failures = 0;        ///< grid poses without IK or with singular J_Sr (left out)
  std::string failure;     ///< non-empty when the covariance is not usable (size, not positive semi-definite)
};
/// `frame_covariance` (optional): the 6×6 covariance of an error ξ = (ρ mm, φ rad) of the measurement's own {B}
/// that every measured pose shares as a left factor exp(ξ) (e.g. bb_T_ee's, Eq. 15, carried to {B}): the
/// identified geometry then describes the rig in that frame, so commanding X reaches exp(−ξ)·X; each draw adds a
/// draw of ξ to δX.
PredictedAccuracy predictedAccuracy(const ErrorModel& error_model, const Geometry& g, const Eigen::MatrixXd& covariance,
                                    const std::vector<Pose>& grid, int draws = 200, std::uint64_t seed = 1,
                                    const Mat6* frame_covariance = nullptr);

}  // namespace stewart
