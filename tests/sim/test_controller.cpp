#include "sim/controller.hpp"

#include "kinematics/geometry_yaml.hpp"
#include "kinematics/safety_envelope.hpp"

#include <catch2/catch.hpp>

using namespace stewart;
using namespace stewart::sim;

namespace {
Geometry reference() { return loadGeometry(std::string(STEWART_SOURCE_DIR) + "/config/platforms/reference.yaml"); }
void settle(SimulatedController& c) {
  for (int k = 0; k < 20000 && c.moving(); ++k) c.step(0.002);
}
}  // namespace

TEST_CASE("controller reaches the nominal IK legs and the platform sits where the truth puts it") {
  const Geometry g = reference();
  TruthOptions to;
  to.error_mm = 1.0;
  const Truth truth = drawTruth(g, to);
  SimulatedController c(g, truth);
  const Pose X{g.home.t + Vec3(30, -20, 10), Vec3(0.05, -0.03, 0.08)};
  REQUIRE(c.requestPose(X));
  CHECK(c.moving());
  settle(c);
  REQUIRE_FALSE(c.moving());
  const LegVector q = c.readings();
  CHECK((q - inverseKinematics(g, X).q).cwiseAbs().maxCoeff() <= 0.0005 * 6 + 0.001);  // noise + 1 µm quantisation
  for (int i = 0; i < kLegs; ++i) CHECK(std::abs(std::round(q[i] / 0.001) * 0.001 - q[i]) < 1e-9);
  const FkResult real = c.truePose();
  REQUIRE(real.ok());
  const FkResult expect = forwardKinematics(truth.geometry, inverseKinematics(g, X).q, X);
  CHECK(poseDifference(real.pose, expect.pose).cwiseAbs().maxCoeff() < 1e-9);
  CHECK(poseDifference(real.pose, X).head<3>().norm() > 0.1);  // the geometry errors show
}

TEST_CASE("controller refuses poses outside the workspace") {
  const Geometry g = reference();
  const Truth truth = drawTruth(g, TruthOptions{});
  SimulatedController c(g, truth);
  std::string why;
  CHECK_FALSE(c.requestPose(Pose{g.home.t + Vec3(0, 0, 400), Vec3::Zero()}, &why));
  CHECK(why.find("stroke") != std::string::npos);
  CHECK_FALSE(c.moving());
}

TEST_CASE("backlash and actuator scale error act on the true extensions only") {
  const Geometry g = reference();
  Truth truth;
  truth.geometry = g;
  truth.effects.backlash_mm = 0.02;
  truth.effects.actuator_scale[2] = 1.001;
  ControllerOptions o;
  o.encoder_noise_mm = 0;
  SimulatedController c(g, truth, o);
  Pose up = g.home;
  up.t[2] += 20;
  REQUIRE(c.requestPose(up));
  settle(c);
  const LegVector m = c.motorPositions(), e = c.trueExtensions();
  CHECK(e[0] == Approx(m[0] - 0.01).margin(1e-12));            // lags by half the dead band going out
  CHECK(e[2] == Approx(1.001 * (m[2] - 0.01)).margin(1e-12));  // and the scale error
  REQUIRE(c.requestPose(g.home));
  settle(c);
  CHECK(c.trueExtensions()[0] == Approx(c.motorPositions()[0] + 0.01).margin(1e-12));  // and the other way back
}

TEST_CASE("controller: the speed limits of a request ([P1]) slow the move, {A} never faster than them") {
  const Geometry g = reference();
  Truth truth;
  truth.geometry = g;
  const Pose X{g.home.t + Vec3(40, -30, 10), Vec3(0.05, -0.03, 0.08)};
  auto timed = [&](double v, double w, double* peak_v, double* peak_w) {
    SimulatedController c(g, truth);
    REQUIRE(c.requestPose(X, nullptr, v, w));
    Pose last = c.truePose().pose;
    double t = 0;
    *peak_v = *peak_w = 0;
    for (int k = 0; k < 100000 && c.moving(); ++k) {
      c.step(0.01);
      t += 0.01;
      const Pose now = c.truePose().pose;
      *peak_v = std::max(*peak_v, (now.t - last.t).norm() / 0.01);
      *peak_w = std::max(*peak_w, rotationBetween(last, now) / 0.01);
      last = now;
    }
    return t;
  };
  double v0, w0, v1, w1;
  const double free_s = timed(0, 0, &v0, &w0);
  const double limited_s = timed(10, 0.02, &v1, &w1);
  INFO("free " << free_s << " s (" << v0 << " mm/s), limited " << limited_s << " s (" << v1 << " mm/s, " << w1 << " rad/s)");
  const double T = std::max((X.t - g.home.t).norm() / 10, rotationBetween(g.home, X) / 0.02);
  CHECK(limited_s >= T);
  CHECK(limited_s > 2 * free_s);
  CHECK(v0 > 10);
  CHECK(v1 <= 10 * 1.05);   // linear in q ≈ straight in {A} (first order)
  CHECK(w1 <= 0.02 * 1.05);
}
