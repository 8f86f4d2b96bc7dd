// One simulated linear actuator: a trapezoidal velocity profile (limited
// velocity and acceleration) toward its commanded position, as a servo
// drive's profile generator moves it. Time in µs, positions in mm.
#pragma once

#include <cstdint>

namespace stewart::sim {

struct ActuatorLimits {
  double v_max = 50.0;   ///< mm/s
  double a_max = 200.0;  ///< mm/s²
};

class TrapezoidalActuator {
 public:
  explicit TrapezoidalActuator(ActuatorLimits limits = {}, double q0 = 0.0) : lim_(limits), q_(q0) {}

  /// Moves to `target` no faster than `v_limit` (mm/s; 0 or above v_max: v_max).
  void command(double target, double v_limit = 0) {
    target_ = target;
    v_cap_ = v_limit > 0 && v_limit < lim_.v_max ? v_limit : lim_.v_max;
  }
  /// Advances the motion by dt seconds (exact integration of the profile
  /// within the step: accelerate, cruise, or brake to stop at the target).
  void step(double dt);

  double position() const { return q_; }
  double velocity() const { return v_; }
  double target() const { return target_; }
  bool atTarget() const { return q_ == target_ && v_ == 0.0; }

 private:
  ActuatorLimits lim_;
  double q_ = 0, v_ = 0, target_ = 0;
  double v_cap_ = lim_.v_max;  ///< this move's speed limit
};

}  // namespace stewart::sim
