#include "kinematics/reachable_poses.hpp"

#include "kinematics/pose_set.hpp"

namespace stewart {

namespace {

Pose along(const Geometry& g, const Vec6& dir, double s) {
  return Pose{g.home.t + s * dir.head<3>(), g.home.angles + s * dir.tail<3>()};
}

bool inside(const Geometry& g, const Vec6& dir, double s) { return checkWorkspace(g, along(g, dir, s)).ok(); }

/// Largest s ∈ [0, 1] such that every pose home + t·dir, t ≤ s, was found
/// inside (walked in 1/32 steps, the first failure bisected to 1e-4).
double boundary(const Geometry& g, const Vec6& dir) {
  constexpr int kSteps = 32;
  double lo = 0, hi = -1;
  for (int k = 1; k <= kSteps; ++k) {
    const double s = static_cast<double>(k) / kSteps;
    if (!inside(g, dir, s)) {
      hi = s;
      break;
    }
    lo = s;
  }
  if (hi < 0) return 1.0;
  while (hi - lo > 1e-4) {
    const double mid = 0.5 * (lo + hi);
    (inside(g, dir, mid) ? lo : hi) = mid;
  }
  return lo;
}

}  // namespace

std::vector<Pose> reachableCandidates(const Geometry& g, int n_rays, const ReachableSpec& spec) {
  static const int bases[6] = {2, 3, 5, 7, 11, 13};
  std::vector<Pose> out;
  if (!checkWorkspace(g, g.home).ok()) return out;
  for (int idx = 1; idx <= n_rays; ++idx) {
    Vec6 dir;
    for (int k = 0; k < 6; ++k) dir[k] = 2.0 * halton(idx, bases[k]) - 1.0;
    dir.head<3>() = dir.head<3>().cwiseProduct(spec.position_reach_mm);
    dir.tail<3>() = dir.tail<3>().cwiseProduct(spec.orientation_reach_rad);
    const double s = boundary(g, dir) * (1.0 - spec.margin);
    if (s <= 0) continue;
    for (double f : spec.fractions) {
      const Pose p = along(g, dir, s * f);
      if (checkWorkspace(g, p).ok()) out.push_back(p);
    }
  }
  return out;
}

}  // namespace stewart
