#include "sim/controller.hpp"

#include "kinematics/safety_envelope.hpp"
#include "kinematics/workspace.hpp"

#include <algorithm>
#include <cmath>

namespace stewart::sim {

SimulatedController::SimulatedController(const Geometry& nominal, const Truth& truth, const ControllerOptions& opt)
    : nominal_(nominal), truth_(truth), opt_(opt), rng_(opt.seed) {
  const IkResult home = inverseKinematics(nominal, nominal.home);
  for (int i = 0; i < kLegs; ++i) {
    axes_[i] = TrapezoidalActuator(opt.limits, home.q[i]);
    axes_[i].command(home.q[i]);
    ext_[i] = home.q[i];
  }
  q_cmd_ = home.q;
  requested_ = nominal.home;
  last_true_ = nominal.home;
}

bool SimulatedController::requestPose(const Pose& X, std::string* reason, double max_speed_mm_s,
                                      double max_angular_speed_rad_s) {
  const WorkspaceCheck c = checkWorkspace(nominal_, X);
  if (!c.ok()) {
    if (reason) *reason = "pose request refused: " + describe(nominal_, c);
    return false;
  }
  q_cmd_ = inverseKinematics(nominal_, X).q;
  double T = 0;
  if (max_speed_mm_s > 0) T = (X.t - requested_.t).norm() / max_speed_mm_s;
  if (max_angular_speed_rad_s > 0) T = std::max(T, rotationBetween(requested_, X) / max_angular_speed_rad_s);
  requested_ = X;
  for (int i = 0; i < kLegs; ++i) {
    const double dq = std::abs(q_cmd_[i] - axes_[i].position());
    axes_[i].command(q_cmd_[i], T > 0 ? std::max(dq / T, 1e-3) : 0.0);
  }
  return true;
}

void SimulatedController::step(double dt) {
  const double half = 0.5 * truth_.effects.backlash_mm;
  for (int i = 0; i < kLegs; ++i) {
    axes_[i].step(dt);
    const double m = axes_[i].position();
    // Backlash: the output follows the motor only once the dead band is taken up.
    if (m - ext_[i] > half) ext_[i] = m - half;
    else if (ext_[i] - m > half) ext_[i] = m + half;
  }
}

LegVector SimulatedController::readings() {
  LegVector q;
  const double res = opt_.encoder_resolution_mm;
  for (int i = 0; i < kLegs; ++i) {
    double v = axes_[i].position() + opt_.encoder_noise_mm * noise_(rng_);
    q[i] = res > 0 ? std::round(v / res) * res : v;
  }
  return q;
}

LegVector SimulatedController::motorPositions() const {
  LegVector q;
  for (int i = 0; i < kLegs; ++i) q[i] = axes_[i].position();
  return q;
}

LegVector SimulatedController::trueExtensions() const {
  LegVector q;
  for (int i = 0; i < kLegs; ++i) q[i] = truth_.effects.actuator_scale[i] * ext_[i];
  return q;
}

FkResult SimulatedController::truePose() {
  const FkResult r = forwardKinematics(truth_.geometry, trueExtensions(), last_true_, fk_);
  if (r.ok()) last_true_ = r.pose;
  return r;
}

bool SimulatedController::moving() const {
  for (const auto& a : axes_)
    if (!a.atTarget()) return true;
  return false;
}

}  // namespace stewart::sim
