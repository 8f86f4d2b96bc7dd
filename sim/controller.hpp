// The simulated platform controller ([E1]): obeys pose requests with the
// nominal IK, moves each actuator on a trapezoidal profile, and reads its
// encoders with quantisation and noise. The platform really sits where the
// true geometry puts it for the true actuator extensions (scale error and
// backlash applied). No allocation after construction.
#pragma once

#include "kinematics/forward_kinematics.hpp"
#include "sim/actuator.hpp"
#include "sim/truth.hpp"

#include <random>
#include <string>

namespace stewart::sim {

struct ControllerOptions {
  ActuatorLimits limits;
  double encoder_resolution_mm = 0.001;  ///< 1 µm quantisation
  double encoder_noise_mm = 0.0005;      ///< Gaussian σ before quantisation
  std::uint64_t seed = 1;
};

class SimulatedController {
 public:
  SimulatedController(const Geometry& nominal, const Truth& truth, const ControllerOptions& opt = {});

  /// Accepts a pose request (nominal IK inside the nominal workspace), or
  /// refuses it with the reason; a refused request leaves the motion as it was.
  /// Speed limits > 0 ([P1], stewart.pose_request_t): the legs move in step, each at |Δq_i| / T with
  /// T = max(|Δt| / max_speed, Δθ / max_angular_speed) from the last requested pose, so that {A} moves
  /// no faster than the limits on a straight line between the two poses (to first order).
  bool requestPose(const Pose& X, std::string* reason = nullptr, double max_speed_mm_s = 0,
                   double max_angular_speed_rad_s = 0);

  /// Advances the actuators by dt seconds.
  void step(double dt);

  /// Encoder readings q_i (mm): motor-side positions, noisy and quantised.
  LegVector readings();
  /// Motor-side positions (exact).
  LegVector motorPositions() const;
  /// True leg extensions after backlash and scale error.
  LegVector trueExtensions() const;
  /// Where the platform really is (true FK of the true extensions).
  FkResult truePose();

  bool moving() const;
  const Pose& requested() const { return requested_; }
  const LegVector& commanded() const { return q_cmd_; }

 private:
  const Geometry& nominal_;
  const Truth& truth_;
  ControllerOptions opt_;
  std::array<TrapezoidalActuator, kLegs> axes_;
  LegVector ext_ = LegVector::Zero();  // drive-train output (after backlash), before scale
  LegVector q_cmd_ = LegVector::Zero();
  Pose requested_;
  Pose last_true_;
  FkWorkspace fk_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> noise_{0.0, 1.0};
};

}  // namespace stewart::sim
