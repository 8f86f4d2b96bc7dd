// Candidate poses over the platform's whole reachable workspace (issue K2
// item 5): the information a pose carries about the 42 parameters grows with
// its distance from home, so an optimal pose set wants poses near the edge of
// what the legs' strokes, the joints' cones and the legs' clearance allow —
// not only the corners of the Fig. 2 box.
//
// Each candidate lies on a ray from home in the 6-D pose space, direction
// u ∈ [−1, 1]⁶ from a Halton sequence (bases 2, 3, 5, 7, 11, 13) scaled by
// the search reach (position mm, orientation rad): the ray is walked from home
// until the first pose outside the workspace (Masory & Wang check), the
// boundary located by bisection, and the candidates placed at the given
// fractions of the boundary distance less a safety margin.
#pragma once

#include "kinematics/workspace.hpp"

#include <vector>

namespace stewart {

struct ReachableSpec {
  Vec3 position_reach_mm = Vec3::Constant(200.0);            ///< search half-range per axis about home
  Vec3 orientation_reach_rad = Vec3::Constant(45.0 * M_PI / 180.0);
  /// Fraction of the boundary distance kept as clearance (the true platform
  /// differs from the nominal one; a pose just inside the nominal limits may
  /// not be inside the true ones).
  double margin = 0.02;
  /// Candidates per ray, at these fractions of the (margin-reduced) boundary distance.
  std::vector<double> fractions{1.0};
};

/// Up to n_rays × fractions candidate poses, every one inside the workspace
/// (rays whose first step is already outside give none).
std::vector<Pose> reachableCandidates(const Geometry& g, int n_rays, const ReachableSpec& spec = {});

}  // namespace stewart
