// Small helpers shared by kinematics/ and vision/ (one definition each instead of a copy per file).
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <vector>

namespace stewart {

inline constexpr double kTwoPi = 6.283185307179586;

/// Median of v (the mean of the two middle values for an even count); 0 for an empty v.
inline double median(std::vector<double> v) {
  if (v.empty()) return 0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  double m = *mid;
  if (v.size() % 2 == 0) m = 0.5 * (m + *std::max_element(v.begin(), mid));
  return m;
}

/// [v]×: the cross-product matrix, [v]× u = v × u.
inline Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

}  // namespace stewart
