#include "kinematics/pose_set.hpp"

namespace stewart {

namespace {

std::vector<double> nodes(int count, double half) {
  std::vector<double> v;
  if (count <= 1) return {0.0};
  for (int k = 0; k < count; ++k) v.push_back(-half + 2.0 * half * k / (count - 1));
  return v;
}

std::vector<Vec3> grid3(const std::array<int, 3>& n, const Vec3& half, bool centre) {
  std::vector<Vec3> out;
  for (double x : nodes(n[0], half[0]))
    for (double y : nodes(n[1], half[1]))
      for (double z : nodes(n[2], half[2])) out.emplace_back(x, y, z);
  if (centre) {
    bool has = false;
    for (const Vec3& p : out) has = has || p.isZero(0);
    if (!has) out.insert(out.begin(), Vec3::Zero());
  }
  return out;
}

void addChecked(const Geometry& g, const Pose& p, PoseSet& set) {
  const WorkspaceCheck c = checkWorkspace(g, p);
  if (c.ok()) set.poses.push_back(p);
  else set.rejected.push_back({p, describe(g, c)});
}

}  // namespace

int PoseSetSpec::gridSize() const {
  return static_cast<int>(grid3(position_nodes, position_half_range, position_centre).size() *
                          grid3(orientation_nodes, orientation_half_range, orientation_centre).size());
}

PoseSet gridPoseSet(const Geometry& g, const PoseSetSpec& spec) {
  PoseSet set;
  const auto P = grid3(spec.position_nodes, spec.position_half_range, spec.position_centre);
  const auto O = grid3(spec.orientation_nodes, spec.orientation_half_range, spec.orientation_centre);
  for (const Vec3& dp : P)
    for (const Vec3& dth : O) addChecked(g, Pose{g.home.t + dp, g.home.angles + dth}, set);
  return set;
}

PoseSet haltonPoseSet(const Geometry& g, const PoseSetSpec& spec, int n) {
  static const int bases[6] = {2, 3, 5, 7, 11, 13};
  PoseSet set;
  for (int idx = 1; static_cast<int>(set.poses.size()) < n && idx < 1000 * std::max(1, n); ++idx) {
    Vec6 u;
    for (int k = 0; k < 6; ++k) u[k] = 2.0 * halton(idx, bases[k]) - 1.0;
    const Pose p{g.home.t + u.head<3>().cwiseProduct(spec.position_half_range),
                 g.home.angles + u.tail<3>().cwiseProduct(spec.orientation_half_range)};
    addChecked(g, p, set);
  }
  return set;
}

PoseSet measurementPoseSet(const Geometry& g, const PoseSetSpec& spec, int n) {
  if (n == spec.gridSize()) return gridPoseSet(g, spec);
  return haltonPoseSet(g, spec, n);
}

std::vector<Pose> randomWorkspacePoses(const Geometry& g, const PoseSetSpec& spec, int n, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Pose> out;
  for (long tries = 0; static_cast<int>(out.size()) < n && tries < 1000L * std::max(1, n); ++tries) {
    Pose p = g.home;
    for (int k = 0; k < 3; ++k) p.t[k] += u(rng) * spec.position_half_range[k];
    for (int k = 0; k < 3; ++k) p.angles[k] += u(rng) * spec.orientation_half_range[k];
    if (checkWorkspace(g, p).ok()) out.push_back(p);
  }
  return out;
}

double halton(int index, int base) {
  double f = 1, r = 0;
  for (int i = index; i > 0; i /= base) {
    f /= base;
    r += f * (i % base);
  }
  return r;
}

}  // namespace stewart
