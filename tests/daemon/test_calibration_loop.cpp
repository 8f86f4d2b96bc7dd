// The calibration loop of stewart-calibd ([D2]) in simulated time: the
// simulated controller of sim/ obeys the loop's pose requests, a pair record
// every 50 ms carries its leg readings and the true pose + noise. Covers the
// whole schedule through journal, identification, gate and session files; the
// latched parameters; commands; determinism; and kill/resume at 20 random points.
#include "daemon/calibration_loop.hpp"

#include "kinematics/geometry_yaml.hpp"
#include "kinematics/inverse_kinematics.hpp"
#include "kinematics/schedule_io.hpp"
#include "sim/controller.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>
#include <stewart/command_t.hpp>
#include <stewart/kinematic_params_t.hpp>
#include <stewart/pose_request_t.hpp>
#include <stewart/schedule_status_t.hpp>

#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <mutex>
#include <random>

using namespace stewart;
using namespace stewart::daemon;
namespace fs = std::filesystem;

namespace {

const std::string kSrc = STEWART_SOURCE_DIR;
const bool kQuiet = [] {
  spdlog::set_level(spdlog::level::warn);  // the loop logs every transition at info
  return true;
}();

struct Outbox : MessageOut {
  sim::SimulatedController* ctrl = nullptr;  ///< obeys the requests when set
  Channels ch;
  int requests = 0, statuses = 0;
  std::vector<stewart::kinematic_params_t> params;
  std::vector<stewart::schedule_status_t> status;
  void publish(const std::string& channel, const std::vector<std::uint8_t>& b, std::int64_t) override {
    if (channel == ch.pose_request) {
      stewart::pose_request_t m;
      REQUIRE(m.decode(b.data(), 0, static_cast<int>(b.size())) > 0);
      ++requests;
      if (ctrl) {
        Pose p;
        p.t = Vec3(m.t_mm[0], m.t_mm[1], m.t_mm[2]);
        p.angles = Vec3(m.angles_rad[0], m.angles_rad[1], m.angles_rad[2]);
        ctrl->requestPose(p);
      }
    } else if (channel == ch.params) {
      stewart::kinematic_params_t m;
      REQUIRE(m.decode(b.data(), 0, static_cast<int>(b.size())) > 0);
      params.push_back(m);
    } else if (channel == ch.schedule_status) {
      stewart::schedule_status_t m;
      REQUIRE(m.decode(b.data(), 0, static_cast<int>(b.size())) > 0);
      status.push_back(m);
    }
  }
};

std::string freshDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("stewart-test-loop-" + name);
  fs::remove_all(d);
  return d.string();
}

CalibrationSetup setupFor(const Geometry& g, const std::string& dir) {
  CalibrationSetup s;
  s.nominal = g;
  s.current = g;
  s.params_source = "reference.yaml";
  s.schedule_path = kSrc + "/config/schedules/quick.yaml";
  s.schedule = loadSchedule(s.schedule_path);
  s.config.autostart = true;
  s.session_dir = dir;
  s.synchronous_identification = true;
  return s;
}

/// Runs the reactive simulated rig against `loop` until it finishes (or `done` says so), plus
/// `after_us`, returning every record it gave the loop.
std::vector<FrameRecord> runRig(CalibrationLoop& loop, sim::SimulatedController& ctrl, std::int64_t after_us = 0,
                                const std::function<bool()>& done = {}) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n(0, 1);
  std::vector<FrameRecord> frames;
  const std::int64_t t0 = 1'765'000'000'000'000LL;
  std::int64_t done_at = -1;
  for (std::int64_t t = t0; t < t0 + 2'000'000'000LL; t += 2000) {
    ctrl.step(0.002);
    if ((t - t0) % 50000 != 0) continue;
    FrameRecord r;
    r.utime = t;
    r.seq = static_cast<std::int64_t>(frames.size()) + 1;
    r.legs_status = LegLookupStatus::Interpolated;
    r.q = ctrl.readings();
    const FkResult real = ctrl.truePose();
    r.valid = real.ok();
    r.pose = real.pose;
    for (int k = 0; k < 3; ++k) r.pose.t[k] += 0.01 * n(rng);
    for (int k = 0; k < 3; ++k) r.pose.angles[k] += 5e-5 * n(rng);
    Vec6 v;
    v << Vec3::Constant(1e-4), Vec3::Constant(2.5e-9);
    r.covariance = v.asDiagonal();
    frames.push_back(r);
    loop.onFrame(r);
    if (done_at < 0 && (done ? done() : loop.finished())) done_at = t;
    if (done_at >= 0 && t - done_at >= after_us) break;
  }
  return frames;
}

/// The reference platform, a default truth and the simulated controller obeying `out`'s requests.
struct SimRig {
  Geometry g = loadGeometry(kSrc + "/config/platforms/reference.yaml");
  sim::Truth truth = sim::drawTruth(g, sim::TruthOptions{});
  sim::SimulatedController ctrl{g, truth};
  Outbox out;
  SimRig() { out.ctrl = &ctrl; }
  SimRig(const SimRig&) = delete;  // ctrl refers to g and truth
};

int lines(const std::string& path) {
  std::ifstream in(path);
  int n = 0;
  for (std::string l; std::getline(in, l);) ++n;
  return n;
}

}  // namespace

TEST_CASE("calibration loop: a whole schedule through journal, identification, gate and session files") {
  SimRig rig;
  const Geometry& g = rig.g;
  sim::SimulatedController& ctrl = rig.ctrl;
  Outbox& out = rig.out;
  const std::string dir = freshDir("whole");
  CalibrationLoop loop(setupFor(g, dir), out);
  REQUIRE(loop.open().empty());
  // Nominal parameters are latched from the first tick on.
  runRig(loop, ctrl, 3'000'000);
  REQUIRE(loop.state() == ScheduleState::Done);
  REQUIRE(loop.result());
  const CalibrationResult& r = *loop.result();
  CHECK(r.accepted);
  CHECK(r.n_calibration == 16);
  CHECK(r.n_validation == 8);
  CHECK(r.validation.after.mean_mm < 0.1 * r.validation.before.mean_mm);
  CHECK(out.requests == 24);
  // Journal: header + one line per captured sample.
  CHECK(lines(dir + "/journal.jsonl") == 1 + 24);
  for (const char* f : {"geometry.yaml", "report.json", "report.txt", "samples.csv"}) CHECK(fs::exists(dir + "/" + f));
  const Geometry identified = loadGeometry(dir + "/geometry.yaml");
  CHECK((identified.parameters() - r.summary.identified.parameters()).cwiseAbs().maxCoeff() < 1e-9);
  std::ifstream rj(dir + "/report.json");
  const auto j = nlohmann::json::parse(rj);
  for (const char* k : {"before_mean_mm", "before_max_mm", "after_mean_mm", "after_max_mm", "before_mean_deg",
                        "before_max_deg", "after_mean_deg", "after_max_deg", "improvement_position_pct",
                        "improvement_orientation_pct", "identified_params", "iterations", "condition_number",
                        "n_poses", "schedule_s", "identification_s", "frames_dropped"})
    CHECK(j.contains(k));
  CHECK(j["schedule_s"].get<double>() > 10.0);
  // Parameters: nominal first, then identified, latched (several identical messages after DONE).
  REQUIRE(!out.params.empty());
  CHECK(out.params.front().source == stewart::kinematic_params_t::SOURCE_NOMINAL);
  CHECK(out.params.front().model.empty());
  int identified_msgs = 0;
  for (const auto& p : out.params)
    if (p.source == stewart::kinematic_params_t::SOURCE_IDENTIFIED) {
      ++identified_msgs;
      CHECK(p.delta_zeta_mm[0] == Approx(r.summary.delta_zeta[0]).margin(1e-12));
      CHECK(p.n_poses == 16);
      CHECK(p.model == "paper");  // the paper's model: no k_i
      for (int i = 0; i < 6; ++i) CHECK((p.actuator_scale[i] == 0.0 && p.actuator_scale_std_dev[i] == 0.0));
    }
  CHECK(identified_msgs >= 3);
  CHECK(out.params.back().after_mean_mm == Approx(r.validation.after.mean_mm));
  // Status messages walk through the states.
  bool saw_capturing = false, saw_done = false;
  for (const auto& s : out.status) {
    saw_capturing = saw_capturing || s.state == stewart::schedule_status_t::STATE_CAPTURING;
    saw_done = saw_done || s.state == stewart::schedule_status_t::STATE_DONE;
  }
  CHECK(saw_capturing);
  CHECK(saw_done);
}

TEST_CASE("calibration loop: the identification result is an event — the job wakes the owner, nothing polls for it", "[D3]") {
  SimRig rig;
  CalibrationSetup s = setupFor(rig.g, freshDir("event"));
  s.synchronous_identification = false;  // as live: the job on its own thread
  CalibrationLoop loop(s, rig.out);
  std::mutex m;
  std::condition_variable cv;
  int wakes = 0;
  loop.setEventWake([&] {
    std::lock_guard<std::mutex> l(m);
    ++wakes;
    cv.notify_all();
  });
  REQUIRE(loop.open().empty());
  const auto frames = runRig(loop, rig.ctrl, 0, [&] { return loop.state() == ScheduleState::Identifying; });
  REQUIRE(loop.state() == ScheduleState::Identifying);
  {
    std::unique_lock<std::mutex> l(m);
    REQUIRE(cv.wait_for(l, std::chrono::seconds(60), [&] { return wakes > 0; }));
  }
  // The result waits for the loop's thread: the clock's ticks do not apply it.
  CHECK(wakes == 1);
  loop.tick(frames.back().utime);
  CHECK(loop.state() == ScheduleState::Identifying);
  CHECK_FALSE(loop.result());
  const std::size_t statuses = rig.out.status.size();
  loop.deliverEvents();
  REQUIRE(loop.result());
  CHECK(loop.result()->accepted);
  CHECK(loop.state() == ScheduleState::Done);
  REQUIRE(rig.out.status.size() > statuses);
  CHECK(rig.out.status.back().state == stewart::schedule_status_t::STATE_DONE);
  CHECK(rig.out.status.back().utime == frames.back().utime);  // at the loop's clock when it was applied
  CHECK(rig.out.params.back().source == stewart::kinematic_params_t::SOURCE_IDENTIFIED);
}

TEST_CASE("calibration loop: the paper+scale model publishes its k_i and its name in kinematic_params_t", "[K2]") {
  SimRig rig;
  for (int i = 0; i < kLegs; ++i) rig.truth.effects.actuator_scale[static_cast<std::size_t>(i)] = 1.0 + (i % 2 ? 2e-3 : -2e-3);
  CalibrationSetup s = setupFor(rig.g, freshDir("paper-scale"));
  s.config.identification.identification.model = "paper+scale";
  CalibrationLoop loop(s, rig.out);
  REQUIRE(loop.open().empty());
  runRig(loop, rig.ctrl, 3'000'000);
  REQUIRE(loop.result());
  const CalibrationResult& r = *loop.result();
  INFO(r.reason);
  REQUIRE(r.accepted);
  REQUIRE(r.summary.model == "paper+scale");
  REQUIRE(r.summary.std_dev_params.size() == kParams + kLegs);
  REQUIRE(!rig.out.params.empty());
  CHECK(rig.out.params.front().source == stewart::kinematic_params_t::SOURCE_NOMINAL);
  CHECK(rig.out.params.front().model.empty());
  const stewart::kinematic_params_t& p = rig.out.params.back();
  REQUIRE(p.source == stewart::kinematic_params_t::SOURCE_IDENTIFIED);
  CHECK(p.model == "paper+scale");
  for (int i = 0; i < kLegs; ++i) {
    const auto ii = static_cast<std::size_t>(i);
    CHECK(p.actuator_scale[i] == r.summary.identified.k[ii]);
    CHECK(p.actuator_scale_std_dev[i] == r.summary.std_dev_params[kParams + i]);
    CHECK(p.actuator_scale_std_dev[i] > 0);
    // The simulated actuators are off by -/+0.2 %: identified within 5 standard deviations (and the sign right).
    const double truth_k = rig.truth.effects.actuator_scale[ii] - 1.0;
    CHECK(std::abs(p.actuator_scale[i] - truth_k) < 5 * p.actuator_scale_std_dev[i] + 2e-4);
    CHECK(p.actuator_scale[i] * truth_k > 0);
  }
}

TEST_CASE("calibration loop: same records give the same parameters, and a kill at 20 random points and resume, bit-identical") {
  SimRig rig;
  const Geometry& g = rig.g;
  sim::SimulatedController& ctrl = rig.ctrl;
  Outbox& live_out = rig.out;
  std::vector<FrameRecord> frames;
  Vec42 reference = Vec42::Zero();
  {
    CalibrationLoop live(setupFor(g, freshDir("live")), live_out);
    REQUIRE(live.open().empty());
    frames = runRig(live, ctrl);
    REQUIRE(live.result());
    REQUIRE(live.result()->accepted);
    reference = live.result()->summary.delta_zeta;
  }
  // The recorded input again (a replay): bit-identical.
  {
    Outbox o;
    CalibrationLoop again(setupFor(g, freshDir("again")), o);
    REQUIRE(again.open().empty());
    for (const auto& f : frames) again.onFrame(f);
    REQUIRE(again.result());
    CHECK((again.result()->summary.delta_zeta.array() == reference.array()).all());
  }
  // Killed after k records (the journal is all that survives), resumed on the same input.
  std::mt19937_64 rng(2024);
  std::uniform_int_distribution<std::size_t> at(1, frames.size() - 1);
  for (int trial = 0; trial < 20; ++trial) {
    const std::size_t k = at(rng);
    const std::string dir = freshDir("kill");
    {
      Outbox o;
      CalibrationLoop first(setupFor(g, dir), o);
      REQUIRE(first.open().empty());
      for (std::size_t i = 0; i < k; ++i) first.onFrame(frames[i]);
    }  // gone: nothing but the fsync'ed journal is kept
    Outbox o;
    CalibrationSetup s = setupFor(g, dir);
    s.resume = true;
    CalibrationLoop second(s, o);
    REQUIRE(second.open().empty());
    for (const auto& f : frames) second.onFrame(f);
    INFO("killed after record " << k << " of " << frames.size());
    REQUIRE(second.result());
    CHECK((second.result()->summary.delta_zeta.array() == reference.array()).all());
    CHECK(second.samples().size() == 24);
  }
}

TEST_CASE("calibration loop: start by command, abort, reset, and a used session is refused without --resume") {
  SimRig rig;
  const Geometry& g = rig.g;
  sim::SimulatedController& ctrl = rig.ctrl;
  Outbox& out = rig.out;
  const std::string dir = freshDir("commands");
  CalibrationSetup s = setupFor(g, dir);
  s.config.autostart = false;
  auto loop_owner = std::make_unique<CalibrationLoop>(s, out);
  CalibrationLoop& loop = *loop_owner;
  REQUIRE(loop.open().empty());
  FrameRecord r;
  r.utime = 1'765'000'000'000'000LL;
  r.legs_status = LegLookupStatus::Interpolated;
  r.q = ctrl.readings();
  for (int i = 0; i < 10; ++i, r.utime += 50000) loop.onFrame(r);
  CHECK(loop.state() == ScheduleState::Idle);
  CHECK(out.requests == 0);
  loop.onCommand(stewart::command_t::COMMAND_START, "", "test", r.utime);
  CHECK(loop.state() == ScheduleState::Moving);
  CHECK(out.requests == 1);
  loop.onCommand(stewart::command_t::COMMAND_SKIP_POSE, "", "test", r.utime);
  CHECK(out.requests == 2);
  loop.onCommand(stewart::command_t::COMMAND_ABORT, "operator stop", "test", r.utime);
  CHECK(loop.state() == ScheduleState::Aborted);
  CHECK(out.status.back().message == "operator stop");
  loop.onCommand(stewart::command_t::COMMAND_RESET, "", "test", r.utime);
  CHECK(loop.state() == ScheduleState::Idle);
  loop.onCommand(stewart::command_t::COMMAND_IDENTIFY_NOW, "", "test", r.utime);
  CHECK(loop.state() == ScheduleState::Idle);  // refused: no samples
  loop.onCommand(42, "", "test", r.utime);
  CHECK(out.status.back().message.find("unknown command 42") != std::string::npos);

  // The skip went into the journal: a new loop on the same directory without resume is refused —
  // while the first one runs by the session lock, after it stopped by the journal.
  Outbox o2;
  {
    CalibrationLoop concurrent(setupFor(g, dir), o2);
    CHECK(concurrent.open().find("in use by another stewart-calibd") != std::string::npos);
  }
  loop_owner.reset();
  CalibrationLoop other(setupFor(g, dir), o2);
  const std::string err = other.open();
  CHECK(err.find("--resume") != std::string::npos);
}

TEST_CASE("calibration loop: --params starts from identified parameters, which the requests and messages use") {
  const Geometry g = loadGeometry(kSrc + "/config/platforms/reference.yaml");
  Vec42 dz = Vec42::Zero();
  dz[0] = 0.7;   // B1.x
  dz[6] = -0.4;  // S1
  CalibrationSetup s = setupFor(g, freshDir("params"));
  s.current = g.perturbed(dz);
  s.current.k[2] = 1.5e-3;  // a geometry file of the paper+scale model carries actuator_scale
  s.params_identified = true;
  s.params_source = "sessions/cal-earlier/geometry.yaml";
  std::vector<stewart::pose_request_t> requests;
  struct Capture : Outbox {
    std::vector<stewart::pose_request_t>* req = nullptr;
    void publish(const std::string& channel, const std::vector<std::uint8_t>& b, std::int64_t t) override {
      Outbox::publish(channel, b, t);
      if (channel == ch.pose_request) {
        stewart::pose_request_t m;
        m.decode(b.data(), 0, static_cast<int>(b.size()));
        req->push_back(m);
      }
    }
  } cap;
  cap.req = &requests;
  CalibrationLoop loop(s, cap);
  REQUIRE(loop.open().empty());
  FrameRecord r;
  r.utime = 1'765'000'000'000'000LL;
  r.legs_status = LegLookupStatus::Interpolated;
  loop.onFrame(r);
  REQUIRE(!cap.params.empty());
  const auto& p = cap.params.front();
  CHECK(p.source == stewart::kinematic_params_t::SOURCE_IDENTIFIED);
  CHECK(p.calibration_id == "sessions/cal-earlier/geometry.yaml");
  CHECK(p.delta_zeta_mm[0] == Approx(0.7).margin(1e-12));
  CHECK(p.delta_zeta_mm[6] == Approx(-0.4).margin(1e-12));
  CHECK(p.model == "paper+scale");
  CHECK(p.actuator_scale[2] == 1.5e-3);
  CHECK(p.actuator_scale[0] == 0.0);
  REQUIRE(requests.size() == 1);
  const Pose target = s.schedule.calibration.front();
  const LegVector q_current = inverseKinematics(s.current, target).q, q_nominal = inverseKinematics(g, target).q;
  CHECK(std::abs(requests[0].q_expected_mm[0] - q_current(0)) < 1e-9);
  CHECK(std::abs(q_current(0) - q_nominal(0)) > 0.1);  // the request really follows --params
}

// [R1] defect 5: two daemons could share a session (the journal then held every pose twice and
// --resume accepted "48 samples" for 24 poses), and two daemons on one URL both drove the platform.
TEST_CASE("calibration loop: one daemon per session, and another daemon's pose requests stop the schedule", "[R1]") {
  SimRig rig;
  const Geometry& g = rig.g;
  Outbox& out = rig.out;
  const std::string dir = freshDir("two-daemons");
  CalibrationSetup s = setupFor(g, dir);
  s.config.autostart = false;
  s.resume = true;  // opens the journal at once
  CalibrationLoop first(s, out);
  REQUIRE(first.open().empty());
  {
    Outbox o2;
    CalibrationLoop second(s, o2);
    const std::string err = second.open();
    CHECK(err.find("is in use by another stewart-calibd (pid ") != std::string::npos);
  }
  {  // a replay into the same directory is refused the same way
    Outbox o3;
    CalibrationSetup r = s;
    r.resume = false;
    r.config.autostart = true;
    CalibrationLoop third(r, o3);
    CHECK_FALSE(third.open().empty());
  }

  FrameRecord f;
  f.utime = 1'765'000'000'000'000LL;
  f.legs_status = LegLookupStatus::Interpolated;
  f.q = rig.ctrl.readings();
  for (int i = 0; i < 5; ++i, f.utime += 50000) first.onFrame(f);
  first.onCommand(stewart::command_t::COMMAND_START, "", "test", f.utime);
  REQUIRE(first.state() == ScheduleState::Moving);
  // A second daemon (another session) starts requesting poses on the same channel.
  first.onForeignPoseRequest("cal-20261215-other", f.utime);
  CHECK(first.state() == ScheduleState::Aborted);
  CHECK(out.status.back().message.find("another stewart-calibd (session cal-20261215-other)") != std::string::npos);
  CHECK(first.counters().foreign_pose_requests == 1);
  // While its requests keep coming, START is refused; 10 s after the last one it is accepted again.
  first.onCommand(stewart::command_t::COMMAND_RESET, "", "test", f.utime);
  first.onCommand(stewart::command_t::COMMAND_START, "", "test", f.utime + 1'000'000);
  CHECK(first.state() == ScheduleState::Idle);
  CHECK(out.status.back().message.find("start refused") != std::string::npos);
  first.onCommand(stewart::command_t::COMMAND_START, "", "test", f.utime + 11'000'000);
  CHECK(first.state() == ScheduleState::Moving);
}

TEST_CASE("calibration loop: the watchdog aborts within the configured time when the legs stop, and on silent cameras",
          "[P1]") {
  SimRig rig;
  sim::SimulatedController& ctrl = rig.ctrl;
  Outbox& out = rig.out;
  CalibrationSetup s = setupFor(rig.g, freshDir("watchdog"));
  s.config.watchdog.legs_silent_us = 400'000;
  s.config.watchdog.cameras_silent_us = 1'500'000;
  auto loop = std::make_unique<CalibrationLoop>(s, out);
  REQUIRE(loop->open().empty());
  // Idle, then moving: legs at every pair (20 Hz) for 2 s of driving.
  FrameRecord r;
  r.utime = 1'765'000'000'000'000LL;
  r.legs_status = LegLookupStatus::Interpolated;
  auto pair = [&] {
    for (int k = 0; k < 25; ++k) ctrl.step(0.002);
    r.q = ctrl.readings();
    ++r.seq;
    loop->onFrame(r);
    r.utime += 50000;
  };
  for (int i = 0; i < 40; ++i) pair();
  REQUIRE(driving(loop->state()));
  const int requests = out.requests;
  // The legs stop: the pairs keep coming without them.
  const std::int64_t last_legs = r.utime - 50000;
  r.legs_status = LegLookupStatus::Unavailable;
  std::int64_t aborted_at = -1;
  for (int i = 0; i < 40 && aborted_at < 0; ++i) {
    pair();
    if (loop->state() == ScheduleState::Aborted) aborted_at = r.utime - 50000;
  }
  REQUIRE(aborted_at > 0);
  INFO("aborted " << (aborted_at - last_legs) / 1000 << " ms after the last leg reading");
  CHECK(aborted_at - last_legs > 400'000);
  CHECK(aborted_at - last_legs <= 400'000 + 50'000);  // within one pair period of the limit
  CHECK(out.status.back().state == stewart::schedule_status_t::STATE_ABORTED);
  CHECK(out.status.back().message.find("watchdog: no leg readings") != std::string::npos);
  for (int i = 0; i < 100; ++i) pair();
  CHECK(out.requests == requests);  // nothing requested after the abort
  // RESET and START again; then the cameras stop (no pair at all): the wall-clock silence aborts.
  r.legs_status = LegLookupStatus::Interpolated;
  loop->onCommand(stewart::command_t::COMMAND_RESET, "", "test", r.utime);
  loop->onCommand(stewart::command_t::COMMAND_START, "", "test", r.utime);
  pair();
  REQUIRE(driving(loop->state()));
  loop->camerasSilent(1'400'000);
  CHECK(driving(loop->state()));
  loop->camerasSilent(1'600'000);
  CHECK(loop->state() == ScheduleState::Aborted);
  CHECK(out.status.back().message.find("watchdog: no stereo pairs for 1.60 s") != std::string::npos);
  // While idle, silence is no reason to abort.
  loop->onCommand(stewart::command_t::COMMAND_RESET, "", "test", r.utime);
  loop->camerasSilent(10'000'000);
  CHECK(loop->state() == ScheduleState::Idle);
}
