// [D3] item 1: one frame assembler for live and replay, so replay reads every input
// layout live reads. A log of separate LEFT/RIGHT image_t messages used to be
// skipped by replay without a word (0 pairs); now both layouts of the same
// synthetic rig replay to the same measured poses, bit for bit.
#include "daemon/replay.hpp"
#include "daemon_test_support.hpp"
#include "daemon/stage_factory.hpp"
#include "tests/fixtures/dots_rig/synth_publisher.hpp"

#include <catch2/catch.hpp>
#include <lcm/lcm-cpp.hpp>
#include <spdlog/spdlog.h>
#include <stewart/measured_pose_t.hpp>

#include <filesystem>
#include <map>
#include <mutex>

using namespace stewart;
using namespace stewart::daemon;
using namespace stewart::dots_rig;
namespace fs = std::filesystem;

namespace {

struct Logger {
  std::mutex m;
  lcm::LogFile* log = nullptr;
  void onAny(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
    std::lock_guard<std::mutex> l(m);
    lcm::LogEvent ev;
    ev.timestamp = rbuf->recv_utime;
    ev.channel = channel;
    ev.datalen = static_cast<int32_t>(rbuf->data_size);
    ev.data = rbuf->data;
    log->writeEvent(&ev);
  }
};

DaemonConfig configFor(InputMode mode) {
  DaemonConfig cfg = dotsRig().daemon;  // the stand-in rig's fast stage: the subject is the input path
  cfg.lcm_url = "memq://";
  cfg.input_mode = mode;
  return cfg;
}

/// Publishes the synthetic rig (seed 21, 1.2 s at 10 pairs/s) in `mode` into an LCM log.
std::int64_t recordLog(const DaemonConfig& cfg, const std::string& path) {
  lcm::LCM lcm("memq://");
  REQUIRE(lcm.good());
  auto log = std::make_unique<lcm::LogFile>(path, "w");
  REQUIRE(log->good());
  Logger logger;
  logger.log = log.get();
  lcm.subscribe(".*", &Logger::onAny, &logger);
  SynthOptions o;
  o.images_hz = 10;
  o.legs_hz = 100;
  o.duration_s = 1.2;
  o.seed = 21;
  o.quiet = true;
  std::atomic<bool> never{false};
  std::atomic<bool> stop{false};
  std::thread rx([&] {
    while (!stop.load()) lcm.handleTimeout(20);
  });
  const SynthStats st = runSynthPublisher(cfg, dotsRig().dots, o, lcm, never);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  stop = true;
  rx.join();
  return st.pairs;
}

/// Replays `log` measuring every pair; the measured poses by utime (in order).
std::map<std::int64_t, stewart::measured_pose_t> replayPoses(const DaemonConfig& cfg, const std::string& log,
                                                             const fs::path& dir, std::int64_t& pairs) {
  const CalibrationSetup setup = test::setupOf(cfg);
  ReplayOptions ro;
  ro.logs = {log};
  ro.out_dir = (dir / "out").string();
  ro.out_log = (dir / "poses.lcm").string();
  ro.progress = false;
  ro.measure_all = true;
  const auto results = runReplay(cfg, setup, makeStageFactory(cfg), ro);
  REQUIRE(results.size() == 1);
  INFO(results[0].message);
  CHECK(results[0].bad_messages == 0);
  // No schedule was started: the FAILED line says so and what to do ([R1] defect 9: it had an empty reason).
  CHECK(results[0].message.find("the schedule was never started: give --start") != std::string::npos);
  pairs = results[0].pairs;
  std::map<std::int64_t, stewart::measured_pose_t> poses;
  lcm::LogFile back(*ro.out_log, "r");
  REQUIRE(back.good());
  while (const lcm::LogEvent* ev = back.readNextEvent()) {
    if (ev->channel != cfg.channels.pose) continue;
    stewart::measured_pose_t p;
    REQUIRE(p.decode(ev->data, 0, ev->datalen) == ev->datalen);
    poses[p.utime] = p;
  }
  return poses;
}

}  // namespace

TEST_CASE("replay reads image_pair logs like live, to the same poses as an images_t log of the same rig", "[daemon][D3]") {
  spdlog::set_level(spdlog::level::err);
  const fs::path dir = test::freshTempDir("replay-inputs");
  fs::create_directories(dir / "a");
  fs::create_directories(dir / "b");
  const DaemonConfig together = configFor(InputMode::ImagesT), apart = configFor(InputMode::ImagePair);
  const std::int64_t published_a = recordLog(together, (dir / "images_t.lcm").string());
  const std::int64_t published_b = recordLog(apart, (dir / "image_pair.lcm").string());
  REQUIRE(published_a == published_b);
  std::int64_t pairs_a = 0, pairs_b = 0;
  const auto a = replayPoses(together, (dir / "images_t.lcm").string(), dir / "a", pairs_a);
  const auto b = replayPoses(apart, (dir / "image_pair.lcm").string(), dir / "b", pairs_b);
  CHECK(pairs_a == published_a);
  CHECK(pairs_b == published_b);  // before: 0 (the halves were ignored)
  REQUIRE(a.size() == b.size());
  REQUIRE(a.size() == static_cast<std::size_t>(published_a));
  // The two recordings ran at different wall-clock times: the pairs correspond in order.
  int ok = 0;
  for (auto ia = a.begin(), ib = b.begin(); ia != a.end(); ++ia, ++ib) {
    const auto& pa = ia->second;
    const auto& pb = ib->second;
    CHECK(pa.seq == pb.seq);
    CHECK(pa.status == pb.status);
    for (int k = 0; k < 3; ++k) {
      CHECK(pa.t_mm[k] == pb.t_mm[k]);
      CHECK(pa.angles_rad[k] == pb.angles_rad[k]);
    }
    for (int k = 0; k < 6; ++k) CHECK(pa.q_mm[k] == pb.q_mm[k]);
    ok += pa.status == stewart::measured_pose_t::STATUS_OK;
  }
  CHECK(ok == static_cast<int>(a.size()));
}
