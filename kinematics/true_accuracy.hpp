// True accuracy after compensation (issue K2 item 6): the accuracy a platform
// owner sees. Command a pose X; the controller computes the leg readings from
// the identified geometry G, q = IK_G(X) (Eq. 1); the real platform — the true
// geometry T — goes to FK_T(q). The error is dP, dΦ (Eq. 20) between X and
// FK_T(q), over a dense grid of the workspace. Needs a truth: the simulation,
// stewart-sim, or generated datasets.
#pragma once

#include "kinematics/accuracy.hpp"
#include "kinematics/pose_set.hpp"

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

}  // namespace stewart
