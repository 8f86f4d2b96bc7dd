// [P1] safe bring-up in the schedule: the safety envelope (a pose outside it, or a step above its
// limit, is never requested — it is skipped with the reason), the operator gate (--confirm-each waits
// for CONTINUE, with no timeout running), the speed limits in every request, the dry run and the
// watchdog's pure logic. Simulated time with the simulated controller of sim/.
#include "daemon/schedule/dry_run.hpp"
#include "daemon/schedule/watchdog.hpp"
#include "kinematics/forward_kinematics.hpp"
#include "tests/daemon/schedule/schedule_test_support.hpp"

#include <catch2/catch.hpp>

using namespace stewart;
using namespace stewart::daemon;
using namespace stewart::daemon::test;

namespace {

Pose at(const Geometry& g, double x, double y, double z, double alpha_deg = 0) {
  return Pose{g.home.t + Vec3(x, y, z), Vec3(alpha_deg * M_PI / 180, 0, 0)};
}

ScheduleOptions envelopeOptions(const Geometry& g) {
  ScheduleOptions o;
  o.envelope.home = g.home;
  o.envelope.max_distance_mm = 50;
  o.envelope.max_rotation_rad = 8 * M_PI / 180;
  o.envelope.max_step_mm = 30;
  o.envelope.max_step_rad = 6 * M_PI / 180;
  o.envelope.max_speed_mm_s = 20;
  o.envelope.max_angular_speed_rad_s = 0.1;
  o.move_timeout_us = 5'000'000;
  return o;
}

/// Where the simulated platform is (forward kinematics of its readings).
Pose platformAt(const Geometry& g, sim::SimulatedController& c) { return forwardKinematics(g, c.readings(), g.home).pose; }

}  // namespace

TEST_CASE("a pose outside the safety envelope or a step above its limit is never requested") {
  IdealRig rig;
  const Geometry& g = rig.g;
  sim::SimulatedController& ctrl = rig.ctrl;
  Recorder& rec = rig.rec;
  Schedule s;
  s.calibration = {at(g, 10, 0, 0),    // 1: inside, step 10 mm from home
                   at(g, 55, 0, 0),    // 2: 55 mm from home > 50
                   at(g, -25, 0, 0),   // 3: step 35 mm from pose 1 > 30
                   at(g, 10, 0, 0, 9), // 4: 9 deg from home > 8
                   at(g, 10, 0, 0, 7), // 5: 7 deg step from pose 1 > 6
                   at(g, 10, 20, 0)};  // 6: step 20 mm from pose 1: requested
  const ScheduleOptions o = envelopeOptions(g);
  ScheduleRunner runner(g, s, rec, o);
  std::mt19937_64 rng(5);
  std::int64_t t = 0;
  // The platform at home, seen by the runner before the start.
  for (; t < 200'000; t += 2000) runner.onLegs(t, ctrl.readings());
  runner.start(t);
  std::vector<double> steps;
  while (t < 60'000'000 && runner.state() != ScheduleState::Fault && runner.state() != ScheduleState::Identifying) {
    const std::size_t before = rec.requests.size();
    const Pose where = platformAt(g, ctrl);
    run(runner, ctrl, t, t + 100'000, rng);
    for (std::size_t k = before; k < rec.requests.size(); ++k) steps.push_back((rec.requests[k].pose.t - where.t).norm());
  }
  REQUIRE(rec.requests.size() == 2);
  CHECK(rec.requests[0].index == 0);
  CHECK(rec.requests[1].index == 5);
  for (double st : steps) CHECK(st <= o.envelope.max_step_mm + 0.05);  // from where the platform was
  for (const PoseTarget& r : rec.requests) {
    CHECK(r.max_speed_mm_s == 20);
    CHECK(r.max_angular_speed_rad_s == 0.1);
  }
  REQUIRE(rec.skips.size() == 4);
  CHECK(rec.skips[0].find("refused by the safety envelope: distance from home 55.000 mm exceeds") != std::string::npos);
  INFO(rec.skips[1] << " | " << rec.skips[3]);
  CHECK(rec.skips[1].find("refused by the safety envelope: step 3") != std::string::npos);
  CHECK(rec.skips[2].find("rotation from home 9.000 deg") != std::string::npos);
  CHECK(rec.skips[3].find("refused by the safety envelope: rotation step 7.0") != std::string::npos);
  CHECK(runner.skipped().size() == 4);
  CHECK(runner.state() == ScheduleState::Fault);  // 2 captured < min_poses
}

TEST_CASE("confirm each move (--confirm-each): every move waits for CONTINUE, with no timeout running meanwhile") {
  IdealRig rig;
  const Geometry& g = rig.g;
  sim::SimulatedController& ctrl = rig.ctrl;
  Recorder& rec = rig.rec;
  Schedule s;
  s.calibration = {at(g, 10, 0, 0), at(g, 0, 10, 0)};
  ScheduleOptions o = envelopeOptions(g);
  o.confirm_each = true;
  ScheduleRunner runner(g, s, rec, o);
  std::mt19937_64 rng(6);
  std::int64_t t = 0;
  runner.start(t);
  CHECK(runner.state() == ScheduleState::WaitingConfirm);
  CHECK(rec.messages.back().find("waiting for CONTINUE") != std::string::npos);
  CHECK(rec.messages.back().find("step 10 mm") != std::string::npos);
  // Far longer than every timeout: nothing is requested, nothing skipped.
  run(runner, ctrl, t, 3 * o.move_timeout_us, rng);
  CHECK(rec.requests.empty());
  CHECK(rec.skips.empty());
  CHECK(runner.state() == ScheduleState::WaitingConfirm);
  CHECK(inProgress(runner.state()));
  CHECK_FALSE(driving(runner.state()));
  runner.confirm(t);
  REQUIRE(rec.requests.size() == 1);
  CHECK(runner.state() == ScheduleState::Moving);
  // Captured, then the next pose waits again.
  while (t < 100'000'000 && runner.state() != ScheduleState::WaitingConfirm) run(runner, ctrl, t, t + 100'000, rng);
  CHECK(rec.captured.size() == 1);
  CHECK(rec.requests.size() == 1);
  CHECK(runner.index() == 1);
  runner.confirm(t);
  CHECK(rec.requests.size() == 2);
  // CONTINUE with nothing waiting changes nothing.
  runner.confirm(t);
  CHECK(rec.requests.size() == 2);
  CHECK(rec.messages.back().find("CONTINUE ignored") != std::string::npos);
  runner.abort(t, "operator");
  CHECK(runner.state() == ScheduleState::Aborted);
}

TEST_CASE("the dry run lists every pose with its step, move time and refusal, in request order") {
  const Geometry g = reference();
  Schedule s;
  s.calibration = {at(g, 10, 0, 0), at(g, 55, 0, 0), at(g, 40, 0, 0), at(g, 0, 0, 400)};
  s.validation = {at(g, 20, 0, 0)};
  const ScheduleOptions o = envelopeOptions(g);
  const DryRunReport r = dryRun(g, s, o);
  REQUIRE(r.poses.size() == 5);
  CHECK(r.poses[0].refused.empty());
  CHECK(r.poses[0].envelope.move_time_s == Approx(0.5));  // 10 mm at 20 mm/s
  CHECK(r.poses[1].refused.find("distance from home") != std::string::npos);
  CHECK(r.poses[2].refused.empty());  // 30 mm from pose 1 (pose 2 was never reached)
  CHECK(r.poses[2].envelope.step_mm == Approx(30));
  CHECK(r.poses[3].refused.find("outside the workspace") != std::string::npos);
  CHECK(r.poses[4].validation);
  CHECK(r.poses[4].envelope.step_mm == Approx(20));
  CHECK(r.refused == 2);
  CHECK(r.move_time_s == Approx(0.5 + 1.5 + 1.0));
  const std::string text = formatDryRun(r, o.envelope);
  CHECK(text.find("5 poses: 2 refused") != std::string::npos);
  CHECK(text.find("step 30 mm") != std::string::npos);
}

TEST_CASE("the watchdog: legs silent longer than the limit while driving, cameras silent, nothing while idle") {
  WatchdogOptions o;
  o.legs_silent_us = 500'000;
  o.cameras_silent_us = 1'000'000;
  Watchdog w(o);
  w.legsSeen(0);
  CHECK(w.checkLegs(5'000'000, false).empty());  // not driving: legs may be silent
  CHECK(w.checkLegs(5'000'000, true).empty());   // driving starts: the watch counts from now
  CHECK(w.checkLegs(5'500'000, true).empty());
  const std::string why = w.checkLegs(5'500'001, true);
  CHECK(why.find("watchdog: no leg readings for 0.50 s") != std::string::npos);
  w.legsSeen(5'600'000);
  CHECK(w.checkLegs(6'000'000, true).empty());
  CHECK(w.checkCameras(999'999, true).empty());
  CHECK(w.checkCameras(1'000'001, false).empty());
  CHECK(w.checkCameras(1'000'001, true).find("no stereo pairs") != std::string::npos);
  Watchdog off(WatchdogOptions{0, 0});
  CHECK(off.checkLegs(1e9, true).empty());
  CHECK(off.checkCameras(1e9, true).empty());
}
