// [D3] item 5: every thread entry point of the daemon catches. A vision worker
// whose stage throws gives that pair a failed pose and restarts the stage; the
// status and calibration threads stop the daemon with the reason in the status
// (receiveLoop returns false, main() exits with the internal-error code) instead
// of std::terminate. And the losses between the workers and the calibration loop
// (feed overwritten, pairs lost in the re-ordering) are counted in the heartbeat.
#include "daemon/daemon.hpp"
#include "daemon_test_support.hpp"
#include "daemon/message_out.hpp"
#include "daemon/stage_factory.hpp"
#include "tests/fixtures/dots_rig/synth_publisher.hpp"
#include "kinematics/schedule_io.hpp"

#include <catch2/catch.hpp>
#include <spdlog/spdlog.h>

#include <atomic>
#include <filesystem>
#include <stdexcept>
#include <thread>

using namespace stewart;
using namespace stewart::daemon;
using namespace stewart::dots_rig;
namespace fs = std::filesystem;

namespace {

DaemonConfig testConfig() {
  DaemonConfig cfg = dotsRig().daemon;  // the stand-in rig's fast stage: the subject here is the threads
  cfg.lcm_url = "memq://";
  cfg.status_period_us = 100'000;
  return cfg;
}

CalibrationSetup idleSetup(const DaemonConfig& cfg, const std::string& name) {
  CalibrationSetup s = test::setupOf(cfg, /*quick_schedule=*/true);  // idle: the thread runs, nothing is requested
  s.session_dir = (test::freshTempDir("faults-" + name) / "session").string();
  return s;
}

struct Run {
  bool receive_ok = true;
  std::string fault;
  std::int64_t pairs = 0;
  stewart::daemon_status_t status;  ///< the heartbeat just before shutdown
  std::int64_t measured = 0, invalid = 0, restarted = 0;
};

/// Daemon (+ idle calibration loop) on memq with the synthetic rig for `seconds`.
Run run(DaemonConfig cfg, const std::string& name, Daemon::FaultInjector inject, double seconds, double hz = 10,
        int prerender = 0) {
  spdlog::set_level(spdlog::level::off);
  lcm::LCM lcm("memq://");
  REQUIRE(lcm.good());
  LcmOut out(lcm);
  CalibrationLoop loop(idleSetup(cfg, name), out);
  REQUIRE(loop.open().empty());
  Daemon d(cfg, lcm, makeStageFactory(cfg), nullptr, &loop);
  d.setFaultInjector(std::move(inject));
  d.start();
  std::atomic<bool> stop{false}, rx_done{false};
  Run r;
  std::thread rx([&] {
    r.receive_ok = d.receiveLoop(stop);
    rx_done = true;
  });
  SynthOptions o;
  o.images_hz = hz;
  o.legs_hz = 100;
  o.duration_s = seconds;
  o.prerender = prerender;
  o.quiet = true;
  const SynthStats st = runSynthPublisher(cfg, dotsRig().dots, o, lcm, rx_done, nullptr);  // stops early when the daemon does
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  r.status = d.makeStatus();
  stop = true;
  rx.join();
  d.shutdown();
  r.fault = d.fault();
  r.pairs = st.pairs;
  r.measured = d.counters().frames_measured.load();
  r.invalid = d.counters().frames_invalid.load();
  r.restarted = d.counters().reasons.get(Reason::StageRestarted);
  spdlog::set_level(spdlog::level::info);
  return r;
}

std::int64_t reasonIn(const stewart::daemon_status_t& st, const std::string& name) {
  for (int i = 0; i < st.n_reasons; ++i)
    if (st.reason[static_cast<std::size_t>(i)] == name) return st.reason_count[static_cast<std::size_t>(i)];
  FAIL("reason " << name << " not in the status");
  return -1;
}

}  // namespace

TEST_CASE("thread faults: a vision worker whose stage throws restarts the stage and goes on", "[daemon][D3]") {
  std::atomic<int> calls{0};
  const Run r = run(testConfig(), "worker", [&](const char* t) {
    if (std::string(t) == "vision worker" && ++calls == 3) throw std::runtime_error("injected: stage bug");
  }, 1.5);
  INFO(r.fault);
  CHECK(r.fault.empty());
  CHECK(r.receive_ok);
  CHECK(r.restarted == 1);
  CHECK(reasonIn(r.status, "pose.stage_restarted") == 1);
  CHECK(r.invalid >= 1);                   // the pair it threw on: a failed pose with the reason
  CHECK(r.measured >= r.pairs - 2);        // the new stage measures the pairs after it
}

TEST_CASE("thread faults: the status thread throws — the daemon stops with the reason", "[daemon][D3]") {
  const Run r = run(testConfig(), "status", [](const char* t) {
    if (std::string(t) == "status") throw std::runtime_error("injected: status bug");
  }, 1.0);
  CHECK_FALSE(r.receive_ok);
  CHECK(r.fault == "status thread failed: injected: status bug");
  CHECK(r.status.message.find("FAULT: status thread failed") == 0);
}

TEST_CASE("thread faults: the calibration thread throws — the daemon stops with the reason", "[daemon][D3]") {
  std::atomic<int> calls{0};
  const Run r = run(testConfig(), "calibration", [&](const char* t) {
    if (std::string(t) == "calibration" && ++calls == 5) throw std::logic_error("injected: loop bug");
  }, 1.0);
  CHECK_FALSE(r.receive_ok);
  CHECK(r.fault == "calibration thread failed: injected: loop bug");
}

TEST_CASE("heartbeat: a stalled calibration thread's losses are counted (feed overwritten, pairs lost)", "[daemon][D3]") {
  DaemonConfig cfg = testConfig();
  cfg.calibration_feed_capacity = 4;
  std::atomic<int> calls{0};
  const Run r = run(cfg, "stall", [&](const char* t) {
    // Stalls once for a second (a full disk under the journal, say) while pairs keep coming.
    if (std::string(t) == "calibration" && ++calls == 3) std::this_thread::sleep_for(std::chrono::seconds(1));
  }, 3.0, 40, 8);
  INFO(r.fault);
  CHECK(r.fault.empty());
  const std::int64_t overwritten = reasonIn(r.status, "calibration.feed_overwritten");
  const std::int64_t lost = reasonIn(r.status, "calibration.frame_lost");
  INFO("overwritten " << overwritten << ", lost " << lost << " of " << r.pairs << " pairs");
  CHECK(overwritten >= 10);     // ~40 pairs arrive during the stall into a ring of 4
  CHECK(lost == overwritten);   // every overwritten pair is a seq gap the re-ordering gives up on
  CHECK(reasonIn(r.status, "calibration.frame_late") == 0);
}
