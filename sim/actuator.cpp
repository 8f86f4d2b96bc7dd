#include "sim/actuator.hpp"

#include <algorithm>
#include <cmath>

namespace stewart::sim {

void TrapezoidalActuator::step(double dt) {
  // Profile generator: the velocity is steered toward
  //   v_cmd = sign(e)·min(v_max, √(2·a_max·|e|))
  // (the fastest speed from which the actuator can still brake to the target)
  // with |dv/dt| ≤ a_max. Sub-steps of ≤ 0.1 ms keep the braking accurate.
  const int n = std::max(1, static_cast<int>(std::ceil(dt / 1e-4)));
  const double h = dt / n;
  for (int k = 0; k < n; ++k) {
    const double e = target_ - q_;
    if (e == 0.0 && v_ == 0.0) return;
    // Speed that brakes to a stop exactly at the target from the next sub-step on.
    const double reach = std::sqrt(std::max(0.0, 2.0 * lim_.a_max * std::abs(e)) + 0.25 * lim_.a_max * lim_.a_max * h * h) -
                         0.5 * lim_.a_max * h;
    const double v_cmd = (e > 0 ? 1.0 : -1.0) * std::min(v_cap_, reach);
    const double v = v_ + std::clamp(v_cmd - v_, -lim_.a_max * h, lim_.a_max * h);
    double q = q_ + 0.5 * (v_ + v) * h;
    if ((target_ - q) * (e > 0 ? 1.0 : -1.0) <= 0.0 || std::abs(target_ - q) < 1e-12) {
      q_ = target_;  // arrives within this sub-step (at braking speed ≤ a_max·h)
      v_ = 0.0;
      return;
    }
    q_ = q;
    v_ = v;
  }
}

}  // namespace stewart::sim
