// Helpers shared by the kinematics tests.
#pragma once

#include "kinematics/geometry_yaml.hpp"
#include "kinematics/pose_set.hpp"

#include <random>
#include <string>

namespace stewart::test {

inline std::string sourceDir() { return STEWART_SOURCE_DIR; }
inline Geometry reference() { return loadGeometry(sourceDir() + "/config/platforms/reference.yaml"); }

/// Uniform random pose inside the reference workspace box (seeded).
inline std::vector<Pose> randomPoses(const Geometry& g, int n, std::uint64_t seed, double pos = 50, double deg = 10) {
  PoseSetSpec spec;
  spec.position_half_range = Vec3::Constant(pos);
  spec.orientation_half_range = Vec3::Constant(deg * M_PI / 180.0);
  std::mt19937_64 rng(seed);
  return randomWorkspacePoses(g, spec, n, rng);
}

}  // namespace stewart::test
