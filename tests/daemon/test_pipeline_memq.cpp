// The whole measurement path in one process over memq://: synthetic pairs in,
// measured poses and status out (acceptance 1 of issue [D1]); and every bad
// input of the issue in one run, the daemon surviving all of them (acceptance 5).
#include "daemon/daemon.hpp"
#include "daemon/stage_factory.hpp"
#include "tests/fixtures/dots_rig/synth_publisher.hpp"

#include <catch2/catch.hpp>
#include <spdlog/spdlog.h>
#include <stewart/measured_pose_t.hpp>

#include <map>
#include <mutex>
#include <thread>

using namespace stewart;
using namespace stewart::daemon;
using namespace stewart::dots_rig;

namespace {

struct Recorder {
  std::mutex m;
  std::map<std::int64_t, stewart::measured_pose_t> truth;
  std::vector<stewart::measured_pose_t> poses;
  std::vector<stewart::daemon_status_t> status;
  void onTruth(const lcm::ReceiveBuffer*, const std::string&, const stewart::measured_pose_t* t) {
    std::lock_guard<std::mutex> l(m);
    truth[t->utime] = *t;
  }
  void onPose(const lcm::ReceiveBuffer*, const std::string&, const stewart::measured_pose_t* p) {
    std::lock_guard<std::mutex> l(m);
    poses.push_back(*p);
  }
  void onStatus(const lcm::ReceiveBuffer*, const std::string&, const stewart::daemon_status_t* s) {
    std::lock_guard<std::mutex> l(m);
    status.push_back(*s);
  }
};

DaemonConfig testConfig() {
  DaemonConfig cfg = dotsRig().daemon;  // the stand-in rig's fast stage: the subject is the path
  cfg.lcm_url = "memq://";
  cfg.status_period_us = 100'000;
  cfg.camera_silent_us = 300'000;
  cfg.legs_silent_us = 300'000;
  return cfg;
}

/// A vision stage three times slower than the cameras (a heavy detector): the
/// real dots stage followed by a pause, so that a flood overruns the queue.
class SlowStage final : public MeasurementStage {
 public:
  explicit SlowStage(std::unique_ptr<MeasurementStage> inner) : inner_(std::move(inner)) {}
  const char* name() const override { return "dots+30ms"; }
  void measure(const StereoInput& in, Measurement& out) override {
    inner_->measure(in, out);
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
  }

 private:
  std::unique_ptr<MeasurementStage> inner_;
};

/// Runs daemon + publisher on one memq LCM; returns what was recorded.
void runSession(const DaemonConfig& cfg, const SynthOptions& o, Recorder& rec, SynthStats& stats, Counters const** counters,
                std::unique_ptr<Daemon>& daemon, lcm::LCM& lcm, bool slow = false, lcm::LCM* legs_lcm = nullptr) {
  // Lambdas, not LCM's member-function subscribe: GCC 12's -fsanitize=vptr instrumentation of the
  // pointer-to-member call in LCM 1.5.3's LCMMHSubscription::cb_func is wrong (README.md, "Sanitizers and fuzzing").
  lcm.subscribe<stewart::measured_pose_t>(o.truth_channel, [&rec](auto* rb, auto& ch, auto* m) { rec.onTruth(rb, ch, m); });
  lcm.subscribe<stewart::measured_pose_t>(cfg.channels.pose, [&rec](auto* rb, auto& ch, auto* m) { rec.onPose(rb, ch, m); });
  lcm.subscribe<stewart::daemon_status_t>(cfg.channels.status,
                                          [&rec](auto* rb, auto& ch, auto* m) { rec.onStatus(rb, ch, m); });
  StageFactory factory = makeStageFactory(cfg);
  if (slow) factory = [factory] { return std::make_unique<SlowStage>(factory()); };
  daemon = std::make_unique<Daemon>(cfg, lcm, factory, legs_lcm);
  daemon->start();
  std::atomic<bool> stop{false};
  std::thread rx([&] { daemon->receiveLoop(stop); });
  std::atomic<bool> never{false};
  stats = runSynthPublisher(cfg, dotsRig().dots, o, lcm, never, legs_lcm);
  std::this_thread::sleep_for(std::chrono::milliseconds(400));  // let the workers and one status tick finish
  stop = true;
  rx.join();
  daemon->shutdown();
  while (lcm.handleTimeout(100) > 0) {
  }  // deliver what is left, the last (STATE_STOPPING) status included
  *counters = &daemon->counters();
}

double posError(const stewart::measured_pose_t& a, const stewart::measured_pose_t& b) {
  double e = 0;
  for (int i = 0; i < 3; ++i) e = std::max(e, std::abs(a.t_mm[i] - b.t_mm[i]));
  return e;
}
double angError(const stewart::measured_pose_t& a, const stewart::measured_pose_t& b) {
  double e = 0;
  for (int i = 0; i < 3; ++i) e = std::max(e, std::abs(a.angles_rad[i] - b.angles_rad[i]));
  return e;
}

}  // namespace

TEST_CASE("memq: synthetic pairs in and measured poses matching the truth out", "[daemon][pipeline]") {
  spdlog::set_level(spdlog::level::warn);
  for (const char* mode : {"images_t", "image_pair"}) {
    DYNAMIC_SECTION("input mode " << mode) {
      DaemonConfig cfg = testConfig();
      cfg.input_mode = std::string(mode) == "images_t" ? InputMode::ImagesT : InputMode::ImagePair;
      SynthOptions o;
      o.images_hz = 10;
      o.legs_hz = 100;
      o.duration_s = 1.5;
      o.seed = 3;
      o.quiet = true;
      lcm::LCM lcm("memq://");
      REQUIRE(lcm.good());
      Recorder rec;
      SynthStats stats;
      const Counters* c = nullptr;
      std::unique_ptr<Daemon> d;
      runSession(cfg, o, rec, stats, &c, d, lcm);
      std::lock_guard<std::mutex> l(rec.m);
      REQUIRE(stats.pairs >= 10);
      CHECK(static_cast<std::int64_t>(rec.poses.size()) == stats.pairs);
      int matched = 0;
      for (const auto& p : rec.poses) {
        REQUIRE(p.status == stewart::measured_pose_t::STATUS_OK);
        const auto t = rec.truth.find(p.utime);
        REQUIRE(t != rec.truth.end());
        CHECK(posError(p, t->second) < 0.1);
        CHECK(angError(p, t->second) < deg2rad(0.03));
        CHECK(p.n_targets == 16);
        // Legs interpolated to the pair's utime agree with IK of the true pose.
        CHECK(p.legs_status != stewart::measured_pose_t::LEGS_UNAVAILABLE);
        // Interpolated: between two exact readings; held: the newest reading is up to 1/legs_hz old.
        const double tol = p.legs_status == stewart::measured_pose_t::LEGS_INTERPOLATED ? 0.01 : 0.5;
        for (int i = 0; i < 6; ++i) CHECK(std::abs(p.q_mm[i] - t->second.q_mm[i]) < tol);
        ++matched;
      }
      CHECK(matched == stats.pairs);
      CHECK(c->frames_in.load() == stats.pairs);
      CHECK(c->leg_messages_in.load() == stats.legs);
      CHECK(c->decode_errors.load() == 0);
      REQUIRE_FALSE(rec.status.empty());
      const auto& last = rec.status.back();
      CHECK(last.state == stewart::daemon_status_t::STATE_STOPPING);
      CHECK(last.frames_measured == stats.pairs);
      CHECK(last.n_stages == 5);
    }
  }
}

TEST_CASE("memq: every bad input of issue D1 in one run and the daemon survives and recovers", "[daemon][pipeline][bad-input]") {
  spdlog::set_level(spdlog::level::err);
  for (const char* mode : {"images_t", "image_pair"}) {
    DYNAMIC_SECTION("input mode " << mode) {
      DaemonConfig cfg = testConfig();
      cfg.input_mode = std::string(mode) == "images_t" ? InputMode::ImagesT : InputMode::ImagePair;
      SynthOptions o;
      o.images_hz = 10;
      o.legs_hz = 100;
      o.duration_s = 2.4;
      o.seed = 4;
      o.bad_inputs = true;
      cfg.lcm_queue_capacity = 100;  // let the whole flood reach the daemon's own queue
      o.quiet = true;
      lcm::LCM lcm("memq://");
      Recorder rec;
      SynthStats stats;
      const Counters* c = nullptr;
      std::unique_ptr<Daemon> d;
      runSession(cfg, o, rec, stats, &c, d, lcm, /*slow=*/true);
      std::lock_guard<std::mutex> l(rec.m);

      std::vector<Reason> expected = {Reason::ImageBadFingerprint, Reason::ImageTruncated, Reason::ImageSizeMismatch,
                                      Reason::ImageCalibrationMismatch, Reason::ImageUnknownPixelFormat,
                                      Reason::ImageCorruptCompressed, Reason::LegBadFingerprint, Reason::LegTruncated,
                                      Reason::LegNonFinite, Reason::LegDuplicateSeq, Reason::LegOutOfOrderSeq,
                                      Reason::FrameDroppedQueueFull};
      expected.push_back(cfg.input_mode == InputMode::ImagesT ? Reason::ImageMissingLeftRight : Reason::ImageUnpaired);
      for (Reason r : expected) {
        INFO(reasonName(r));
        CHECK(c->reasons.get(r) >= 1);
      }
      // The status reported each reason by name, and the silent cameras, and then their recovery.
      const auto& last = rec.status.back();
      for (Reason r : expected) {
        bool found = false;
        for (int i = 0; i < last.n_reasons; ++i)
          if (last.reason[static_cast<std::size_t>(i)] == reasonName(r)) found = last.reason_count[static_cast<std::size_t>(i)] >= 1;
        INFO(reasonName(r));
        CHECK(found);
      }
      bool silent = false, recovered = false;
      for (const auto& s : rec.status) {
        if (s.cameras == stewart::daemon_status_t::LINK_SILENT) silent = true;
        if (silent && s.cameras == stewart::daemon_status_t::LINK_OK && s.state == stewart::daemon_status_t::STATE_RUNNING)
          recovered = true;
      }
      CHECK(silent);
      CHECK(recovered);
      // Good pairs after all the bad input are still measured correctly; no leg reading was lost.
      int good_after = 0;
      for (const auto& p : rec.poses) {
        const auto t = rec.truth.find(p.utime);
        if (t == rec.truth.end()) continue;  // flood pairs have no truth
        INFO("pair " << p.seq << " utime " << p.utime << ": " << p.reason);
        REQUIRE(p.status == stewart::measured_pose_t::STATUS_OK);
        CHECK(posError(p, t->second) < 0.1);
        ++good_after;
      }
      CHECK(good_after >= stats.pairs - 1);  // the pair just before the flood may be dropped
      CHECK(c->leg_messages_in.load() == stats.legs + 2);  // + the two malformed leg messages
      CHECK(c->leg_messages_rejected.load() == 2 + 2 + 1);  // malformed, NaN/inf, duplicate
    }
  }
}

TEST_CASE("memq: leg readings on their own LCM are interpolated like the others", "[daemon][pipeline]") {
  spdlog::set_level(spdlog::level::err);
  DaemonConfig cfg = testConfig();
  cfg.legs_lcm_url = "memq://";
  SynthOptions o;
  o.images_hz = 10;
  o.legs_hz = 100;
  o.duration_s = 1.0;
  o.seed = 5;
  o.quiet = true;
  lcm::LCM lcm("memq://"), legs("memq://");  // two separate in-process buses
  Recorder rec;
  SynthStats stats;
  const Counters* c = nullptr;
  std::unique_ptr<Daemon> d;
  runSession(cfg, o, rec, stats, &c, d, lcm, false, &legs);
  std::lock_guard<std::mutex> l(rec.m);
  CHECK(c->leg_messages_in.load() == stats.legs);
  REQUIRE(static_cast<std::int64_t>(rec.poses.size()) == stats.pairs);
  for (const auto& p : rec.poses) {
    const auto t = rec.truth.find(p.utime);
    REQUIRE(t != rec.truth.end());
    CHECK(p.legs_status != stewart::measured_pose_t::LEGS_UNAVAILABLE);
    const double tol = p.legs_status == stewart::measured_pose_t::LEGS_INTERPOLATED ? 0.01 : 0.5;
    for (int i = 0; i < 6; ++i) CHECK(std::abs(p.q_mm[i] - t->second.q_mm[i]) < tol);
  }
}
