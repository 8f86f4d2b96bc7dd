// Measurement pose sets (§3, Fig. 2): nodes spread uniformly in position
// space and, separately, in orientation space ("because the position and
// orientation are two different quantities"), every combination being one
// measurement pose; each pose is checked against the workspace.
#pragma once

#include "kinematics/workspace.hpp"

#include <random>
#include <string>
#include <vector>

namespace stewart {

struct PoseSetSpec {
  /// Box of the position nodes about the home position (± mm on x, y, z).
  Vec3 position_half_range = Vec3(50, 50, 30);
  /// Box of the orientation nodes about the home orientation (± rad on α, β, γ).
  Vec3 orientation_half_range = Vec3::Constant(10.0 * M_PI / 180.0);
  /// Nodes per axis (1 = the centre only); the default 2×2×2 + centre
  /// positions × 2×2×2 orientations gives the paper's 72 poses.
  std::array<int, 3> position_nodes{2, 2, 2};
  bool position_centre = true;
  std::array<int, 3> orientation_nodes{2, 2, 2};
  bool orientation_centre = false;

  int gridSize() const;
};

struct RejectedPose {
  Pose pose;
  std::string reason;
};

struct PoseSet {
  std::vector<Pose> poses;
  std::vector<RejectedPose> rejected;
};

/// The Fig. 2 grid: (position nodes) × (orientation nodes), about home.
PoseSet gridPoseSet(const Geometry& g, const PoseSetSpec& spec);

/// n poses spread uniformly over the same 6-D box by a Halton sequence
/// (bases 2, 3, 5, 7, 11, 13), skipping poses outside the workspace; for pose
/// counts that are not a grid product.
PoseSet haltonPoseSet(const Geometry& g, const PoseSetSpec& spec, int n);
/// The index-th element (index ≥ 1) of the van der Corput sequence in `base`, in [0, 1):
/// one coordinate of a Halton point (bases 2, 3, 5, 7, 11, 13 for the six pose coordinates).
double halton(int index, int base);

/// gridPoseSet when n equals the grid size of spec, else haltonPoseSet.
PoseSet measurementPoseSet(const Geometry& g, const PoseSetSpec& spec, int n);

/// n random poses, uniform in the spec's box, inside the workspace (for
/// validation). Gives up after 1000·n draws (returns fewer).
std::vector<Pose> randomWorkspacePoses(const Geometry& g, const PoseSetSpec& spec, int n, std::mt19937_64& rng);

}  // namespace stewart
