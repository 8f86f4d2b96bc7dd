#include "sim/controller.hpp"

#include "kinematics/geometry_yaml.hpp"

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
