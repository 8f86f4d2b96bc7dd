#include "vision/targets/ring_geometry.hpp"

#include "kinematics/small_math.hpp"

#include "vision/targets/ring_code.hpp"

#include <algorithm>
#include <cmath>

namespace stewart::vision::targets {
namespace {


// x − round(x): distance to the nearest whole number, signed, in [−0.5, 0.5).
double wrapHalf(double x) { return x - std::floor(x + 0.5); }

}  // namespace

void profileTransitions(const float* profile, int m, double offset, double level, std::vector<double>& angles) {
  angles.clear();
  for (int j = 0; j < m; ++j) {
    const double a = profile[j] - level, b = profile[(j + 1) % m] - level;
    if ((a > 0) == (b > 0)) continue;
    const double t = a / (a - b);  // in [0, 1]: a and b differ in sign (or b = 0)
    double phi = kTwoPi * (j + t + offset) / m;
    phi -= kTwoPi * std::floor(phi / kTwoPi);
    angles.push_back(phi);
  }
}

SegmentGridFit fitSegmentGrid(const std::vector<double>& angles, int bits) {
  SegmentGridFit f;
  if (angles.empty()) return f;
  // Position of each transition within its segment, as an angle on the unit
  // circle; their circular mean is the grid phase that fits best.
  double c = 0, s = 0;
  for (const double a : angles) {
    c += std::cos(a * bits);
    s += std::sin(a * bits);
  }
  const double phase_seg = std::atan2(s, c) / kTwoPi;  // in segments
  double ss = 0;
  for (const double a : angles) {
    const double r = wrapHalf(a * bits / kTwoPi - phase_seg);
    ss += r * r;
    f.max_abs = std::max(f.max_abs, std::abs(r));
  }
  f.rms = std::sqrt(ss / static_cast<double>(angles.size()));
  f.phase = phase_seg * kTwoPi / bits;
  std::vector<double> sorted(angles);
  std::sort(sorted.begin(), sorted.end());
  for (std::size_t i = 0; i < sorted.size(); ++i) {
    const double next = i + 1 < sorted.size() ? sorted[i + 1] : sorted[0] + kTwoPi;
    const double arc = (next - sorted[i]) * bits / kTwoPi;
    f.max_arc = std::max(f.max_arc, arc < 0.5 ? 1.0 - arc : std::abs(wrapHalf(arc)));
  }
  return f;
}

const char* checkSegmentGeometry(const std::vector<double>& angles, int bits, const SegmentGeometryLimits& limits) {
  const std::size_t n = angles.size();
  if (n < 2 || n % 2 || n > static_cast<std::size_t>(bits))
    return "ring arcs do not form a code of N segments (transition count)";
  const SegmentGridFit f = fitSegmentGrid(angles, bits);
  if (f.max_abs > limits.max_residual) return "ring arcs do not start and end on the N-segment boundaries";
  if (f.max_arc > limits.max_arc) return "ring arcs are not whole numbers of segments (another N?)";
  if (f.rms > limits.noise_floor) {
    const double rms_angle = f.rms / bits;  // in turns
    for (const int other : {8, 10, 12, 14, 16}) {
      if (other == bits || n > static_cast<std::size_t>(other)) continue;
      if (fitSegmentGrid(angles, other).rms / other < limits.other_ratio * rms_angle)
        return "ring arcs fit another number of segments better (a target of another N)";
    }
  }
  return nullptr;
}

}  // namespace stewart::vision::targets
