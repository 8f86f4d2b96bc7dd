// The schedule state machine driven by the simulated controller of sim/ and a
// measured pose = true pose + noise at 20 Hz, in simulated time.
#include "daemon/schedule/passive_capture.hpp"
#include "daemon/schedule/schedule_runner.hpp"

#include "kinematics/identification.hpp"
#include "kinematics/pose_set.hpp"
#include "tests/daemon/schedule/schedule_test_support.hpp"

#include <catch2/catch.hpp>

using namespace stewart;
using namespace stewart::daemon;
using namespace stewart::daemon::test;


TEST_CASE("a whole schedule: request, move, settle, capture every pose, then identify") {
  const Geometry g = reference();
  sim::TruthOptions to;
  to.error_mm = 1.0;
  const sim::Truth truth = sim::drawTruth(g, to);
  sim::SimulatedController ctrl(g, truth);
  Recorder rec;
  rec.ctrl = &ctrl;
  Schedule s;
  s.calibration = gridPoseSet(g, PoseSetSpec{}).poses;
  s.calibration.resize(24);
  PoseSetSpec box;
  std::mt19937_64 rng(3);
  s.validation = randomWorkspacePoses(g, box, 4, rng);
  ScheduleRunner runner(g, s, rec);
  std::int64_t t = 1'000'000;
  runner.start(t);
  REQUIRE(rec.requests.size() == 1);
  CHECK(runner.state() == ScheduleState::Moving);
  run(runner, ctrl, t, t + 3'000'000'000LL, rng);
  INFO("skipped: " << (rec.skips.empty() ? "" : rec.skips.front()));
  REQUIRE(runner.state() == ScheduleState::Identifying);
  CHECK(rec.skips.empty());
  CHECK(rec.requests.size() == 28);
  CHECK(rec.captured.size() == 28);
  CHECK(rec.identify_calls == 1);
  CHECK(runner.capturedCalibration() == 24);
  CHECK(rec.identify_with.back().validation);
  // Each sample: legs at the request, pose averaged from 10 frames with a covariance.
  for (const auto& c : rec.identify_with) {
    CHECK(c.pose.used >= 8);
    CHECK((c.q - rec.requests[c.index].q_expected).cwiseAbs().maxCoeff() < 0.01);
    CHECK(c.pose.covariance(0, 0) > 0);
  }
  // The captured samples identify the truth down to the measurement noise.
  std::vector<Sample> samples;
  for (const auto& c : rec.identify_with)
    if (!c.validation) {
      Sample x;
      x.q = c.q;
      x.measured = c.pose.mean;
      x.covariance = c.pose.covariance;
      x.has_covariance = true;
      samples.push_back(x);
    }
  IdentificationOptions io;
  io.weight_by_covariance = true;
  const IdentificationSummary sum = identify(g, samples, io);
  CHECK(sum.converged);
  CHECK(sum.history.back().mean_position_mm < 0.05 * sum.history.front().mean_position_mm);
  runner.identificationFinished(t, true, "published");
  CHECK(runner.state() == ScheduleState::Done);
}

TEST_CASE("unreachable and unmeasurable poses are skipped with their reason and too few poses is a fault") {
  IdealRig rig;
  const Geometry& g = rig.g;
  sim::SimulatedController& ctrl = rig.ctrl;
  Recorder& rec = rig.rec;
  Schedule s;
  s.calibration = {Pose{g.home.t + Vec3(0, 0, 400), Vec3::Zero()},  // outside the workspace: never requested
                   Pose{g.home.t + Vec3(-10, 0, 0), Vec3::Zero()},  // the controller does not move there
                   Pose{g.home.t + Vec3(10, 0, 0), Vec3::Zero()}};
  rec.ignore_requests = 1;
  ScheduleOptions o;
  o.request_repeat_us = 0;  // the controller ignores the request: not repeated here (see the next test)
  o.move_timeout_us = 5'000'000;
  o.capture_timeout_us = 2'000'000;
  o.settle_timeout_us = 2'000'000;
  ScheduleRunner runner(g, s, rec, o);
  std::mt19937_64 rng(1);
  std::int64_t t = 0;
  runner.start(t);
  // Cameras blind throughout: the first pose is outside the workspace (refused before any request), the
  // second is never reached, the third is reached but never settles because no valid pose is measured.
  run(runner, ctrl, t, 40'000'000, rng, true);
  REQUIRE(rec.skips.size() >= 2);
  CHECK(rec.skips[0].find("outside the workspace") != std::string::npos);
  CHECK(rec.requests.front().index == 1);
  CHECK(rec.skips[1].find("not reached") != std::string::npos);
  CHECK(rec.skips[1].find("leg") != std::string::npos);
  REQUIRE(rec.skips.size() == 3);
  CHECK(rec.skips[2].find("settle") != std::string::npos);
  CHECK(runner.state() == ScheduleState::Fault);
  CHECK(rec.messages.back().find("at least 7") != std::string::npos);
  CHECK(rec.identify_calls == 0);
  runner.reset(t);
  CHECK(runner.state() == ScheduleState::Idle);
}

TEST_CASE("a request after which no leg moves is sent again, at most max_request_repeats times") {
  for (const int ignored : {1, 100}) {  // one request lost on the way; a controller that never moves
    IdealRig rig;
    const Geometry& g = rig.g;
    Schedule s;
    for (int i = 0; i < 8; ++i) s.calibration.push_back(Pose{g.home.t + Vec3(4.0 * i - 14, 3, 0), Vec3::Zero()});
    rig.rec.ignore_requests = ignored;
    ScheduleOptions o;
    o.move_timeout_us = 12'000'000;
    o.settle_timeout_us = 3'000'000;
    o.capture_timeout_us = 3'000'000;
    ScheduleRunner runner(g, s, rig.rec, o);
    std::mt19937_64 rng(3);
    std::int64_t t = 0;
    runner.start(t);
    run(runner, rig.ctrl, t, 200'000'000, rng);
    const std::vector<PoseTarget>& req = rig.rec.requests;
    REQUIRE(req.size() >= 2);
    CHECK(req[0].index == req[1].index);  // the same pose again
    if (ignored == 1) {
      // Repeated once, 2 s later; then every pose measured and identified, each requested once more only.
      CHECK(req.size() == s.calibration.size() + 1);
      CHECK(rig.rec.skips.empty());
      CHECK(rig.rec.captured.size() == s.calibration.size());
      CHECK(runner.state() == ScheduleState::Identifying);
      bool said = false;
      for (const std::string& m : rig.rec.messages) said = said || m.find("requested again (1 of at most 3)") != std::string::npos;
      CHECK(said);
    } else {
      // 1 + 3 requests per pose, each pose skipped after the move timeout, saying so; then too few poses.
      CHECK(req.size() == 4 * s.calibration.size());
      REQUIRE(rig.rec.skips.size() == s.calibration.size());
      CHECK(rig.rec.skips[0].find("requested 4 times") != std::string::npos);
      CHECK(runner.state() == ScheduleState::Fault);
    }
  }
}

TEST_CASE("the schedule holds until the measurement gives a valid pose, and faults with the last reason when none comes") {
  Schedule s;
  {
    IdealRig rig;
    s.calibration = gridPoseSet(rig.g, PoseSetSpec{}).poses;
    s.calibration.resize(8);
    ScheduleOptions o;
    o.measurement_timeout_us = 5'000'000;
    ScheduleRunner runner(rig.g, s, rig.rec, o);
    std::mt19937_64 rng(4);
    std::int64_t t = 0;
    runner.start(t);
    CHECK(runner.state() == ScheduleState::WaitingMeasurement);
    CHECK(runner.wantsPoses());  // replay measures these pairs
    CHECK(rig.rec.requests.empty());
    run(runner, rig.ctrl, t, 3'000'000, rng, true);  // 3 s without a valid pose
    CHECK(runner.state() == ScheduleState::WaitingMeasurement);
    CHECK(rig.rec.requests.empty());
    runner.skip(t);  // nothing requested yet: ignored, with a message
    CHECK(rig.rec.skips.empty());
    CHECK(rig.rec.messages.back().find("skip ignored") != std::string::npos);
    run(runner, rig.ctrl, t, t + 100'000, rng);  // the first valid pose: pose 1 is requested
    REQUIRE(rig.rec.requests.size() == 1);
    CHECK(rig.rec.requests[0].index == 0);
    CHECK(runner.state() == ScheduleState::Moving);
    run(runner, rig.ctrl, t, t + 600'000'000, rng);
    CHECK(runner.state() == ScheduleState::Identifying);
    CHECK(rig.rec.skips.empty());
    CHECK(rig.rec.captured.size() == 8);
  }
  {  // none comes: FAULT with the last reason, nothing requested
    IdealRig rig;
    ScheduleOptions o;
    o.measurement_timeout_us = 5'000'000;
    ScheduleRunner runner(rig.g, s, rig.rec, o);
    std::mt19937_64 rng(5);
    std::int64_t t = 0;
    runner.start(t);
    run(runner, rig.ctrl, t, 20'000'000, rng, true);
    CHECK(runner.state() == ScheduleState::Fault);
    CHECK(t < 5'300'000);
    CHECK(rig.rec.requests.empty());
    CHECK(rig.rec.messages.back().find("no valid pose measured within 5 s") != std::string::npos);
    CHECK(rig.rec.messages.back().find("fewer than 3 targets in cluster aa") != std::string::npos);
  }
  {  // a resumed run holds too, then goes on after its last journaled pose
    IdealRig rig;
    ScheduleOptions o;
    o.measurement_timeout_us = 5'000'000;
    ScheduleRunner runner(rig.g, s, rig.rec, o);
    std::mt19937_64 rng(6);
    std::int64_t t = 0;
    runner.resume(t, {}, {{0, "not reached"}, {1, "not reached"}});
    CHECK(runner.state() == ScheduleState::WaitingMeasurement);
    CHECK(rig.rec.requests.empty());
    run(runner, rig.ctrl, t, 100'000, rng);
    REQUIRE(rig.rec.requests.size() == 1);
    CHECK(rig.rec.requests[0].index == 2);
  }
}

TEST_CASE("abort, skip and identify-now commands") {
  IdealRig rig;
  const Geometry& g = rig.g;
  sim::SimulatedController& ctrl = rig.ctrl;
  Recorder& rec = rig.rec;
  Schedule s;
  s.calibration = gridPoseSet(g, PoseSetSpec{}).poses;
  ScheduleRunner runner(g, s, rec);
  std::mt19937_64 rng(2);
  std::int64_t t = 0;
  runner.start(t);
  runner.skip(t);
  CHECK(rec.skips.size() == 1);
  CHECK(runner.index() == 1);
  runner.identifyNow(t);  // nothing captured yet: refused with a message
  CHECK(runner.state() == ScheduleState::Moving);
  CHECK(rec.messages.back().find("refused") != std::string::npos);
  run(runner, ctrl, t, 120'000'000, rng);  // capture a few poses (no identification yet)
  REQUIRE(runner.capturedCalibration() >= 7);
  runner.identifyNow(t);
  CHECK(runner.state() == ScheduleState::Identifying);
  runner.identificationFinished(t, false, "held-out error did not improve");
  CHECK(runner.state() == ScheduleState::Fault);
  runner.reset(t);
  runner.start(t);
  runner.abort(t);
  CHECK(runner.state() == ScheduleState::Aborted);
}


TEST_CASE("passive mode: dwells of a controller moving on its own are captured and matched to the schedule") {
  const Geometry g = reference();
  sim::TruthOptions to;
  to.error_mm = 1.0;
  const sim::Truth truth = sim::drawTruth(g, to);
  sim::SimulatedController ctrl(g, truth);
  Recorder rec;  // no ctrl: the daemon does not command anything in passive mode
  Schedule s;
  s.calibration = gridPoseSet(g, PoseSetSpec{}).poses;
  s.calibration.resize(10);
  PassiveCapture passive(g, s, rec);
  passive.start(0);
  std::mt19937_64 rng(9);
  std::normal_distribution<double> n(0, 1);
  std::int64_t t = 0;
  // The controller visits: an off-schedule pose, then every schedule pose (pose 5 twice, before the last one:
  // once all are in, identification runs and dwells are no longer watched), dwelling 3 s each.
  std::vector<Pose> visits{Pose{g.home.t + Vec3(21, -13, 7), Vec3(0.02, 0, 0)}};
  for (std::size_t k = 0; k < s.calibration.size(); ++k) {
    visits.push_back(s.calibration[k]);
    if (k == 5) visits.push_back(s.calibration[4]);
  }
  for (const Pose& p : visits) {
    REQUIRE(ctrl.requestPose(p));
    for (std::int64_t end = t + 8'000'000; t < end; t += 2000) {
      ctrl.step(0.002);
      passive.onLegs(t, ctrl.readings());
      if (t % 50000 == 0) {
        Pose m = ctrl.truePose().pose;
        for (int k = 0; k < 3; ++k) m.t[k] += 0.01 * n(rng);
        Vec6 v;
        v << Vec3::Constant(1e-4), Vec3::Constant(2.5e-9);
        passive.onPose(t, m, v.asDiagonal(), true);
      }
    }
  }
  CHECK(passive.samples().size() == 10);
  CHECK(passive.unmatchedDwells() == 1);
  CHECK(passive.duplicateDwells() == 1);
  CHECK(passive.complete());
  CHECK(passive.state() == ScheduleState::Identifying);
  CHECK(rec.identify_calls == 1);
  for (const auto& c : passive.samples()) CHECK((c.q - inverseKinematics(g, s.calibration[c.index]).q).cwiseAbs().maxCoeff() < 0.01);
}
