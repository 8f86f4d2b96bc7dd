// kit/controller_client.hpp over memq:// (one in-process LCM): the test plays the daemon — pose requests and
// kinematic parameters out, leg readings in.
#include "kit/controller_client.hpp"

#include "kinematics/geometry_yaml.hpp"

#include <catch2/catch.hpp>

#include <random>
#include <vector>

using namespace stewart;

namespace {

Geometry reference() { return loadGeometry(STEWART_SOURCE_DIR "/config/platforms/reference.yaml"); }

kinematic_params_t paramsOf(const Geometry& g, const std::string& id, std::int8_t source) {
  kinematic_params_t m{};
  m.calibration_id = id;
  m.source = source;
  m.platform = g.name;
  m.model = source == kinematic_params_t::SOURCE_IDENTIFIED ? "paper+scale" : "";
  for (int i = 0; i < kLegs; ++i) {
    for (int k = 0; k < 3; ++k) {
      m.base_joints_mm[i][k] = g.B[i](k);
      m.platform_joints_mm[i][k] = g.A[i](k);
    }
    m.initial_offsets_mm[i] = g.S[i];
    m.actuator_scale[i] = g.k[i];
  }
  return m;
}

pose_request_t requestOf(const Pose& X, int index, int total) {
  pose_request_t m{};
  m.calibration_id = "cal-test";
  m.index = index;
  m.total = total;
  for (int k = 0; k < 3; ++k) {
    m.t_mm[k] = X.t(k);
    m.angles_rad[k] = X.angles(k);
  }
  m.leg_tolerance_mm = 1.0;
  return m;
}

struct Daemon {
  lcm::LCM lcm{"memq://"};
  std::vector<leg_readings_t> legs;
  Daemon() {
    lcm.subscribe("STEWART_LEGS", &Daemon::onLegs, this);
  }
  void onLegs(const lcm::ReceiveBuffer*, const std::string&, const leg_readings_t* m) { legs.push_back(*m); }
  void pump() {
    while (lcm.handleTimeout(0) > 0) {
    }
  }
};

Geometry identifiedOf(const Geometry& nominal, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Vec42 dz;
  for (int i = 0; i < kParams; ++i) dz[i] = u(rng);
  Geometry g = nominal.perturbed(dz);
  for (int i = 0; i < kLegs; ++i) g.k[i] = 1e-3 * u(rng);
  return g;
}

}  // namespace

TEST_CASE("kit client: obeys a pose with the nominal IK and publishes readings with their seq") {
  Daemon d;
  const Geometry nominal = reference();
  kit::ControllerClient c(d.lcm, nominal);
  std::vector<kit::PoseCommand> seen;
  c.onPose([&](const kit::PoseCommand& cmd) {
    seen.push_back(cmd);
    return std::string();
  });
  Pose X = nominal.home;
  X.t += Vec3(10, -5, 8);
  X.angles = Vec3(0.02, -0.01, 0.03);
  const pose_request_t r = requestOf(X, 0, 3);
  d.lcm.publish("STEWART_POSE_REQUEST", &r);
  d.pump();
  REQUIRE(seen.size() == 1);
  const IkResult ik = inverseKinematics(nominal, X);
  CHECK((seen[0].q_target - ik.q).cwiseAbs().maxCoeff() < 1e-12);
  CHECK(seen[0].index == 0);
  CHECK(seen[0].total == 3);
  CHECK(c.obeyed() == 1);
  CHECK(c.publishLegs(1700000000000000, ik.q, leg_readings_t::STATE_MOVING) == 0);
  CHECK(c.publishLegs(1700000000002000, ik.q, leg_readings_t::STATE_HOLDING) == 0);
  d.pump();
  REQUIRE(d.legs.size() == 2);
  CHECK(d.legs[0].seq == 1);
  CHECK(d.legs[1].seq == 2);
  CHECK(d.legs[1].utime == 1700000000002000);
  CHECK(d.legs[1].controller_state == leg_readings_t::STATE_HOLDING);
  CHECK(d.legs[1].q_mm[3] == ik.q[3]);
  CHECK(d.legs[1].controller_message.empty());
}

TEST_CASE("kit client: refuses a pose outside the workspace or one its handler refuses, with the reason") {
  Daemon d;
  const Geometry nominal = reference();
  kit::ControllerClient c(d.lcm, nominal);
  bool estop = false;
  int handled = 0;
  c.onPose([&](const kit::PoseCommand&) {
    ++handled;
    return estop ? std::string("emergency stop pressed") : std::string();
  });
  Pose far = nominal.home;
  far.t.z() += 400;  // 400 mm above home: the actuators' 150 mm stroke cannot reach it
  pose_request_t r = requestOf(far, 1, 3);
  d.lcm.publish("STEWART_POSE_REQUEST", &r);
  d.pump();
  CHECK(handled == 0);  // never handed to the drive
  CHECK(c.refused() == 1);
  c.publishLegs(1, LegVector::Zero());
  d.pump();
  REQUIRE(d.legs.size() == 1);
  CHECK_THAT(d.legs[0].controller_message, Catch::Contains("pose request refused: pose 2/3") &&
                                               Catch::Contains("stroke"));

  estop = true;
  r = requestOf(nominal.home, 2, 3);
  d.lcm.publish("STEWART_POSE_REQUEST", &r);
  d.pump();
  CHECK(handled == 1);
  CHECK(c.message() == "pose request refused: pose 3/3: emergency stop pressed");

  estop = false;
  d.lcm.publish("STEWART_POSE_REQUEST", &r);
  d.pump();
  CHECK(c.obeyed() == 1);
  CHECK(c.message().empty());  // the refusal is over once a request is obeyed
}

TEST_CASE("kit client: applies latched identified parameters once and moves with their IK (k_i included)") {
  Daemon d;
  const Geometry nominal = reference();
  kit::ControllerClient c(d.lcm, nominal);
  int applied = 0;
  c.onParamsApplied([&](const kit::AppliedParams& p, const Geometry&) {
    ++applied;
    CHECK(p.identified);
    CHECK(p.calibration_id == "cal-20261218T103000Z");
    CHECK(p.model == "paper+scale");
  });
  const Geometry truth = identifiedOf(nominal, 7);
  kinematic_params_t m = paramsOf(truth, "cal-20261218T103000Z", kinematic_params_t::SOURCE_IDENTIFIED);
  for (int k = 0; k < 3; ++k) {  // latched: published again every status period
    m.utime = 1000 + k;
    d.lcm.publish("STEWART_KINEMATIC_PARAMS", &m);
  }
  d.pump();
  CHECK(applied == 1);
  CHECK(c.paramsApplied() == 1);
  Pose X = nominal.home;
  X.t += Vec3(-20, 30, -10);
  X.angles = Vec3(-0.05, 0.04, 0.1);
  const IkResult want = inverseKinematics(truth, X);
  const IkResult got = c.legTargets(X);
  REQUIRE(got.ok);
  CHECK((got.q - want.q).cwiseAbs().maxCoeff() < 1e-12);
  // The identified geometry moves the legs away from the nominal targets (by about the δζ of ±1 mm).
  CHECK((got.q - inverseKinematics(nominal, X).q).cwiseAbs().maxCoeff() > 0.05);
  // What the message does not carry stays the nominal file's.
  CHECK(c.geometry().limits.q_max == nominal.limits.q_max);
  CHECK(c.geometry().home.t == nominal.home.t);
}

TEST_CASE("kit client: a malformed parameter message is not applied and says why") {
  Daemon d;
  const Geometry nominal = reference();
  kit::ControllerClient c(d.lcm, nominal);
  kinematic_params_t m = paramsOf(nominal, "cal-bad", kinematic_params_t::SOURCE_IDENTIFIED);
  m.initial_offsets_mm[4] = -3.0;
  d.lcm.publish("STEWART_KINEMATIC_PARAMS", &m);
  d.pump();
  CHECK(c.paramsApplied() == 0);
  CHECK_THAT(c.paramsError(), Catch::Contains("cal-bad") && Catch::Contains("initial offset S5"));
  CHECK(c.geometry().S[4] == nominal.S[4]);
}

TEST_CASE("kit client: the speed limits reach the handler, and the daemon's ABORT reaches the abort handler once",
          "[P1]") {
  Daemon d;
  const Geometry nominal = reference();
  kit::ControllerClient c(d.lcm, nominal);
  std::vector<kit::PoseCommand> seen;
  c.onPose([&](const kit::PoseCommand& cmd) {
    seen.push_back(cmd);
    return std::string();
  });
  std::vector<std::string> aborts;
  c.onAbort([&](const std::string& id, const std::string& why) { aborts.push_back(id + ": " + why); });
  pose_request_t r = requestOf(nominal.home, 0, 2);
  r.max_speed_mm_s = 20;
  r.max_angular_speed_rad_s = 0.1;
  d.lcm.publish("STEWART_POSE_REQUEST", &r);
  d.pump();
  REQUIRE(seen.size() == 1);
  CHECK(seen[0].max_speed_mm_s == 20);
  CHECK(seen[0].max_angular_speed_rad_s == 0.1);
  schedule_status_t st{};
  st.calibration_id = "cal-other";  // not the session driving this controller
  st.state = schedule_status_t::STATE_ABORTED;
  d.lcm.publish("STEWART_SCHEDULE_STATUS", &st);
  st.calibration_id = "cal-test";
  st.state = schedule_status_t::STATE_MOVING;
  d.lcm.publish("STEWART_SCHEDULE_STATUS", &st);
  d.pump();
  CHECK(aborts.empty());
  st.state = schedule_status_t::STATE_ABORTED;
  st.message = "watchdog: no leg readings for 1.05 s while driving the platform (limit 1.00 s)";
  for (int i = 0; i < 3; ++i) d.lcm.publish("STEWART_SCHEDULE_STATUS", &st);  // again every status period
  d.pump();
  REQUIRE(aborts.size() == 1);
  CHECK(aborts[0] == "cal-test: " + st.message);
  CHECK(c.aborts() == 1);
}
