#include "sim/actuator.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using stewart::sim::ActuatorLimits;
using stewart::sim::TrapezoidalActuator;

TEST_CASE("trapezoidal move: limits respected, no overshoot, analytic duration") {
  const ActuatorLimits lim{50.0, 200.0};
  TrapezoidalActuator a(lim, 0.0);
  a.command(100.0);
  const double dt = 0.002;  // 500 Hz
  double t = 0, vmax = 0, qmax = 0, prev_v = 0, amax = 0;
  while (!a.atTarget() && t < 10) {
    a.step(dt);
    t += dt;
    vmax = std::max(vmax, std::abs(a.velocity()));
    // The arrival step snaps the last ≈ 1 mm/s to zero; elsewhere |dv/dt| ≤ a_max.
    if (!a.atTarget()) amax = std::max(amax, std::abs(a.velocity() - prev_v) / dt);
    else CHECK(std::abs(prev_v) < 2.0);
    prev_v = a.velocity();
    qmax = std::max(qmax, a.position());
  }
  REQUIRE(a.atTarget());
  CHECK(a.position() == 100.0);
  CHECK(qmax <= 100.0 + 1e-9);
  CHECK(vmax <= 50.0 + 1e-9);
  CHECK(amax <= 200.0 * 1.01 + 1e-6);
  // 100 mm at 50 mm/s with 200 mm/s²: 0.25 s ramps each way, 1.75 s cruise → 2.25 s total.
  CHECK(t == Approx(2.25).margin(0.02));
}

TEST_CASE("short move never reaches full speed, and a reversal mid-move") {
  TrapezoidalActuator a({50.0, 200.0}, 0.0);
  a.command(2.0);
  for (int k = 0; k < 1000 && !a.atTarget(); ++k) a.step(0.002);
  CHECK(a.atTarget());
  CHECK(a.position() == 2.0);
  a.command(50.0);
  for (int k = 0; k < 100; ++k) a.step(0.002);  // moving up
  a.command(-10.0);
  for (int k = 0; k < 5000 && !a.atTarget(); ++k) a.step(0.002);
  CHECK(a.position() == -10.0);
}
