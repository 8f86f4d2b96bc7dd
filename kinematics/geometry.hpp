// The constant model of a 6-6 Stewart platform (the "Model" of the
// Model/Data split, DESIGN.md): joint centres, initial offsets and limits.
//
// Closed loop of leg i (Eq. 1):  S_i·s_i = t + R·A_i − B_i,
// with leg length S_i + q_i·(1 + k_i) where q_i is the actuator reading and
// k_i the actuator scale factor (0 in the paper's model; the `paper+scale`
// error model of error_model.hpp identifies it).
#pragma once

#include "kinematics/pose.hpp"
#include "kinematics/types.hpp"

#include <optional>
#include <string>

namespace stewart {

/// Optional limits used by the workspace check (Masory & Wang).
struct Limits {
  /// Actuator stroke: q_min ≤ q_i ≤ q_max (mm).
  std::optional<double> q_min, q_max;
  /// Largest angle between a leg and the axis of its base joint (rad).
  std::optional<double> base_joint_cone;
  /// Largest angle between a leg and the axis of its platform joint (rad).
  std::optional<double> platform_joint_cone;
  /// Leg diameter (mm): the legs interfere when two leg axes come closer.
  std::optional<double> leg_diameter;
};

struct Geometry {
  std::string name = "unnamed";
  std::array<Vec3, kLegs> B{};     ///< base joint centres B_i in {B} (mm)
  std::array<Vec3, kLegs> A{};     ///< platform joint centres A_i in {A} (mm)
  std::array<double, kLegs> S{};   ///< initial offsets S_i (mm): leg length at q_i = 0
  /// Actuator scale factors k_i (dimensionless): leg length = S_i + q_i·(1 + k_i).
  /// Zero (the paper's model) unless a `paper+scale` identification set them.
  std::array<double, kLegs> k{};
  /// Axis of each base joint's cone in {B} (unit; default +z of {B}).
  std::array<Vec3, kLegs> base_axis{};
  /// Axis of each platform joint's cone in {A} (unit; default −z of {A}).
  std::array<Vec3, kLegs> platform_axis{};
  Pose home;       ///< home pose (q ≈ 0 for the reference platform)
  Limits limits;

  Geometry();

  /// r_a: radius of the least-squares circle through the six A_i (§2), the
  /// scale of the dimensionless error model (Eq. 2, 14).
  double r_a() const;

  /// RMS distance of the A_i from their centroid: equals r_a when the joints
  /// lie on a circle centred at their centroid; cheap (no fit), used to make
  /// the FK step dimensionless.
  double platformScale() const;

  /// ζ in the order of Eq. 11: [B_1, A_1, S_1, …, B_6, A_6, S_6].
  Vec42 parameters() const;
  /// A copy of this geometry with ζ replaced (limits, axes, home kept).
  Geometry withParameters(const Vec42& zeta) const;
  /// A copy with ζ + δζ.
  Geometry perturbed(const Vec42& delta_zeta) const { return withParameters(parameters() + delta_zeta); }

  /// Leg length of leg i at actuator reading q: S_i + q·(1 + k_i).
  double legLength(int i, double q) const { return S[i] + q * (1.0 + k[i]); }
  /// Actuator reading that gives leg length L: (L − S_i) / (1 + k_i).
  double actuatorReading(int i, double L) const { return (L - S[i]) / (1.0 + k[i]); }
  bool hasActuatorScale() const;

  /// Checks finiteness, distinct joints and a sane r_a; returns an empty
  /// string when valid, else a description of the first problem.
  std::string validate() const;
};

/// Least-squares circle through 3-D points that lie near a plane: the plane
/// by SVD, then the circle in that plane minimising Σ(|p − c| − r)²
/// (algebraic Kåsa fit refined by Gauss–Newton).
struct CircleFit {
  Vec3 centre = Vec3::Zero();
  Vec3 normal = Vec3::UnitZ();
  double radius = 0.0;
  double rms_residual = 0.0;
};
CircleFit fitCircle3d(const Vec3* points, int n);

/// Name of parameter k (0…41) of Eq. 11, e.g. "B3.y", "A1.z", "S6".
std::string parameterName(int k);

}  // namespace stewart
