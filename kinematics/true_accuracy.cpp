#include "kinematics/true_accuracy.hpp"

#include "kinematics/forward_kinematics.hpp"
#include "kinematics/inverse_kinematics.hpp"

namespace stewart {

std::vector<Pose> accuracyGrid(const Geometry& g, const PoseSetSpec& spec, int min_poses) {
  PoseSetSpec dense = spec;
  dense.position_nodes = {4, 4, 4};
  dense.position_centre = false;
  dense.orientation_nodes = {2, 2, 2};
  dense.orientation_centre = true;
  std::vector<Pose> out = gridPoseSet(g, dense).poses;
  if (static_cast<int>(out.size()) < min_poses) {
    const PoseSet extra = haltonPoseSet(g, spec, min_poses - static_cast<int>(out.size()));
    out.insert(out.end(), extra.poses.begin(), extra.poses.end());
  }
  return out;
}

TrueAccuracy trueAccuracy(const Geometry& truth, const Geometry& model, const std::vector<Pose>& grid) {
  TrueAccuracy r;
  FkWorkspace ws;
  for (const Pose& X : grid) {
    const IkResult ik = inverseKinematics(model, X);
    if (!ik.ok) {
      ++r.failures;
      continue;
    }
    const FkResult reached = forwardKinematics(truth, ik.q, X, ws);
    if (!reached.ok()) {
      ++r.failures;
      continue;
    }
    r.commanded.push_back(X);
    r.errors.push_back(poseError(reached.pose, X));
    r.difference.push_back(poseDifference(reached.pose, X));
  }
  r.stats = errorStats(r.errors);
  return r;
}

}  // namespace stewart
