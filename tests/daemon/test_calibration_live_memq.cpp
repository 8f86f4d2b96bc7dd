// The live calibration path of stewart-calibd in one process over memq://
// ([D2] before the [E1] simulator): a scripted controller (sim/'s simulated
// controller) obeys the daemon's pose requests, publishes leg readings at
// 500 Hz and stereo pairs of the stand-in dot rig at 20 Hz, in real time. The
// daemon's calibration thread runs the schedule, identifies, writes the session
// and publishes the identified parameters, latched.
#include "daemon/daemon.hpp"
#include "daemon/message_out.hpp"
#include "daemon/replay.hpp"
#include "daemon/stage_factory.hpp"

#include "kinematics/pose_set.hpp"
#include "sim/controller.hpp"
#include "tests/fixtures/dots_rig/dot_rig.hpp"

#include <bot_core/images_t.hpp>
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>
#include <stewart/kinematic_params_t.hpp>
#include <stewart/leg_readings_t.hpp>
#include <stewart/pose_request_t.hpp>

#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>

using namespace stewart;
using namespace stewart::daemon;
namespace fs = std::filesystem;

namespace {

/// lcm-logger in-process: every message the daemon's LCM delivers, in order.
struct Logger {
  lcm::LogFile* log = nullptr;
  std::int64_t n = 0;
  void onAny(const lcm::ReceiveBuffer* rb, const std::string& channel) {
    lcm::LogEvent ev;
    ev.eventnum = n++;
    ev.timestamp = rb->recv_utime;
    ev.channel = channel;
    ev.datalen = static_cast<std::int32_t>(rb->data_size);
    ev.data = rb->data;
    log->writeEvent(&ev);
  }
};

struct Controller {
  std::mutex m;
  sim::SimulatedController* ctrl = nullptr;
  int requests = 0;
  std::vector<stewart::kinematic_params_t> params;
  void onRequest(const lcm::ReceiveBuffer*, const std::string&, const stewart::pose_request_t* r) {
    std::lock_guard<std::mutex> l(m);
    Pose p;
    p.t = Vec3(r->t_mm[0], r->t_mm[1], r->t_mm[2]);
    p.angles = Vec3(r->angles_rad[0], r->angles_rad[1], r->angles_rad[2]);
    ctrl->requestPose(p);
    ++requests;
  }
  void onParams(const lcm::ReceiveBuffer*, const std::string&, const stewart::kinematic_params_t* p) {
    std::lock_guard<std::mutex> l(m);
    params.push_back(*p);
  }
  int identified() {
    std::lock_guard<std::mutex> l(m);
    int n = 0;
    for (const auto& p : params) n += p.source == stewart::kinematic_params_t::SOURCE_IDENTIFIED;
    return n;
  }
};

bot_core::image_t grayImage(const cv::Mat& g, std::int64_t utime) {
  bot_core::image_t im;
  im.utime = utime;
  im.width = g.cols;
  im.height = g.rows;
  im.row_stride = g.cols;
  im.pixelformat = bot_core::image_t::PIXEL_FORMAT_GRAY;
  im.size = g.cols * g.rows;
  im.data.assign(g.data, g.data + im.size);
  im.nmetadata = 0;
  return im;
}

}  // namespace

TEST_CASE("memq live: pose requests obeyed, schedule captured, parameters identified and latched", "[daemon][calibration]") {
  spdlog::set_level(spdlog::level::warn);
  DaemonConfig cfg = dots_rig::dotsRig().daemon;
  cfg.lcm_url = "memq://";
  cfg.status_period_us = 200'000;
  const Geometry& g = cfg.platform;

  // A short schedule of small moves: 8 calibration + 2 validation poses.
  PoseSetSpec box;
  box.position_half_range = Vec3(12, 12, 8);
  box.orientation_half_range = Vec3::Constant(deg2rad(2.5));
  Schedule schedule;
  schedule.platform = g.name;
  schedule.calibration = haltonPoseSet(g, box, 8).poses;
  std::mt19937_64 rng(5);
  schedule.validation = randomWorkspacePoses(g, box, 2, rng);

  CalibrationSetup setup;
  setup.channels = cfg.channels;
  setup.nominal = g;
  setup.current = g;
  setup.params_source = cfg.platform_path;
  setup.schedule = schedule;
  setup.config = cfg.calibration;
  setup.config.autostart = true;
  setup.config.schedule.move_timeout_us = 5'000'000;
  setup.status_period_us = cfg.status_period_us;
  const fs::path dir = fs::temp_directory_path() / "stewart-test-live-memq" / "cal-live";
  fs::remove_all(dir.parent_path());
  fs::create_directories(dir.parent_path());
  setup.session_dir = dir.string();

  sim::TruthOptions to;
  to.target_mean_position_mm = 1.0;
  const sim::Truth truth = sim::drawTruth(g, to);
  sim::ControllerOptions co;
  co.seed = 9;
  sim::SimulatedController ctrl(g, truth, co);

  lcm::LCM lcm("memq://");
  REQUIRE(lcm.good());
  Controller c;
  c.ctrl = &ctrl;
  // Lambdas, not LCM's member-function subscribe: GCC 12's -fsanitize=vptr instrumentation of the
  // pointer-to-member call in LCM 1.5.3's LCMMHSubscription::cb_func is wrong (README.md, "Sanitizers and fuzzing").
  lcm.subscribe<stewart::pose_request_t>(cfg.channels.pose_request,
                                         [&c](auto* rb, auto& ch, auto* m) { c.onRequest(rb, ch, m); });
  lcm.subscribe<stewart::kinematic_params_t>(cfg.channels.params,
                                             [&c](auto* rb, auto& ch, auto* m) { c.onParams(rb, ch, m); });
  const std::string log_path = (dir.parent_path() / "live.lcm").string();
  auto log = std::make_unique<lcm::LogFile>(log_path, "w");
  REQUIRE(log->good());
  Logger logger;
  logger.log = log.get();
  lcm.subscribeFunction(
      ".*", +[](const lcm::ReceiveBuffer* rb, const std::string& ch, Logger* l) { l->onAny(rb, ch); }, &logger);
  LcmOut out(lcm);
  CalibrationLoop loop(setup, out);
  REQUIRE(loop.open().empty());
  Daemon daemon(cfg, lcm, makeStageFactory(cfg), nullptr, &loop);
  daemon.start();
  std::atomic<bool> stop{false};
  std::thread rx([&] { daemon.receiveLoop(stop); });

  // The rig, in real time: legs every 2 ms, a pair every 50 ms.
  const dots_rig::DotRig rig = dots_rig::makeDotRig(dots_rig::dotsRig().dots);
  const cv::Mat background = dots_rig::makeBackground(cfg.width, cfg.height, 3);
  std::array<cv::Mat, 2> grey;
  for (auto& m : grey) m.create(cfg.height, cfg.width, CV_8UC1);
  const auto t_start = std::chrono::steady_clock::now();
  const std::int64_t utime0 = wallMicros();
  std::int64_t seq = 0;
  int identified_at = -1;
  for (int step = 0; step < 60 * 500; ++step) {  // at most 60 s
    std::this_thread::sleep_until(t_start + std::chrono::microseconds(2000LL * step));
    const std::int64_t utime = utime0 + 2000LL * step;
    LegVector q;
    Pose real;
    {
      std::lock_guard<std::mutex> l(c.m);
      ctrl.step(0.002);
      q = ctrl.readings();
      real = ctrl.truePose().pose;
    }
    stewart::leg_readings_t legs{};
    legs.utime = utime;
    legs.seq = ++seq;
    for (int i = 0; i < 6; ++i) legs.q_mm[i] = q(i);
    lcm.publish(cfg.channels.legs, &legs);
    if (step % 25 == 0) {
      for (int k = 0; k < 2; ++k) dots_rig::renderDots(rig, k, real, background, grey[static_cast<std::size_t>(k)]);
      bot_core::images_t pair;
      pair.utime = utime;
      pair.n_images = 2;
      pair.images = {grayImage(grey[0], utime), grayImage(grey[1], utime)};
      pair.image_types = {bot_core::images_t::LEFT, bot_core::images_t::RIGHT};
      lcm.publish(cfg.channels.stereo, &pair);
    }
    if (identified_at < 0 && c.identified() > 0) identified_at = step;
    if (identified_at >= 0 && step - identified_at > 600) break;  // 1.2 s more: latched copies
  }
  stop = true;
  rx.join();
  daemon.shutdown();

  INFO("last schedule message: " << loop.lastMessage());
  REQUIRE(loop.state() == ScheduleState::Done);
  REQUIRE(loop.result());
  CHECK(loop.result()->accepted);
  CHECK(loop.samples().size() == 10);
  CHECK(c.requests == 10);
  CHECK(loop.result()->validation.after.mean_mm < 0.5 * loop.result()->validation.before.mean_mm);
  CHECK(c.identified() >= 3);  // once on success, then again on every status tick
  CHECK(fs::exists(dir / "geometry.yaml"));
  std::ifstream rj(dir / "report.json");
  const auto j = nlohmann::json::parse(rj);
  CHECK(j["n_poses"].get<int>() == 8);
  CHECK(j.contains("frames_dropped"));
  const Counters& counters = daemon.counters();
  INFO("frames dropped live: " << loop.counters().frames_dropped << " of " << counters.frames_in.load());
  log.reset();  // closed

  // Replay of the log: the same pipeline, as fast as it can, gives the live parameters bit for bit
  // (when the live daemon dropped no pair: a dropped pair is one the replay measures and live did not).
  ReplayOptions ro;
  ro.logs = {log_path};
  ro.out_dir = (dir.parent_path() / "replayed").string();
  ro.progress = false;
  ro.out_log = (dir.parent_path() / "replay-out.lcm").string();
  CalibrationSetup rs = setup;
  const auto results = runReplay(cfg, rs, makeStageFactory(cfg), ro);
  REQUIRE(results.size() == 1);
  CHECK(results[0].ok);
  REQUIRE(results[0].result);
  CHECK(results[0].pairs == counters.frames_in.load());
  if (loop.counters().frames_dropped == 0) {
    CHECK((results[0].result->summary.delta_zeta.array() == loop.result()->summary.delta_zeta.array()).all());
  } else {
    WARN("live dropped pairs: replay compared within 1e-3 mm only");
    CHECK((results[0].result->summary.delta_zeta - loop.result()->summary.delta_zeta).cwiseAbs().maxCoeff() < 1e-3);
  }
  CHECK(fs::exists(ro.out_dir + "/geometry.yaml"));
  // The replay's own outputs went into a log that LCM reads back.
  lcm::LogFile back(*ro.out_log, "r");
  REQUIRE(back.good());
  int params_events = 0, pose_events = 0;
  while (const lcm::LogEvent* ev = back.readNextEvent()) {
    params_events += ev->channel == cfg.channels.params;
    pose_events += ev->channel == cfg.channels.pose;
  }
  CHECK(params_events >= 2);
  CHECK(pose_events == results[0].pairs);

  // Damaged logs: truncated in the middle of an event, and an event header overwritten. Processed
  // up to (and past) the damage, reported, never a crash.
  const auto size = fs::file_size(log_path);
  const std::string truncated = (dir.parent_path() / "truncated.lcm").string();
  const std::string corrupt = (dir.parent_path() / "corrupt.lcm").string();
  fs::copy_file(log_path, truncated, fs::copy_options::overwrite_existing);
  fs::resize_file(truncated, size * 6 / 10 + 12345);
  fs::copy_file(log_path, corrupt, fs::copy_options::overwrite_existing);
  {
    std::fstream f(corrupt, std::ios::in | std::ios::out | std::ios::binary);
    std::vector<char> buf(16 << 20);  // more than one stereo event: a sync word is in there
    f.seekg(static_cast<std::streamoff>(size / 2));
    f.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    const std::string sync("\xED\xA1\xDA\x01", 4);  // an event's sync word
    const auto at = std::string(buf.data(), buf.size()).find(sync);
    REQUIRE(at != std::string::npos);
    f.seekp(static_cast<std::streamoff>(size / 2 + at));
    const std::string junk(64, '\x55');
    f.write(junk.data(), static_cast<std::streamsize>(junk.size()));
  }
  ReplayOptions bad;
  bad.logs = {truncated, corrupt, (dir.parent_path() / "missing.lcm").string()};
  bad.out_dir = (dir.parent_path() / "damaged").string();
  bad.progress = false;
  const auto damaged = runReplay(cfg, rs, makeStageFactory(cfg), bad);
  REQUIRE(damaged.size() == 3);
  for (const auto& r : damaged) {
    INFO(r.log << ": " << r.message);
    CHECK_FALSE(r.ok);
  }
  CHECK(damaged[0].damaged);
  CHECK(damaged[0].message.find("truncated or damaged at byte") != std::string::npos);
  CHECK(damaged[0].pairs > 0);
  CHECK(damaged[1].damaged);
  CHECK(damaged[1].message.find("bytes skipped") != std::string::npos);
  CHECK(damaged[1].pairs > damaged[0].pairs);  // went on after the damage
  CHECK(damaged[2].message.find("cannot open") != std::string::npos);
}
