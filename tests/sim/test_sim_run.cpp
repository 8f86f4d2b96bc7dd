// stewart-sim's run loop and executable ([E1]): pose requests obeyed through
// the message path, leg readings / images / truth on their channels, the --log
// mode read back with lcm::LogFile, schedules, determinism with a seed, and
// the network-safety refusal. No network: a capturing transport or log files.
#include "kinematics/geometry_yaml.hpp"
#include "kinematics/inverse_kinematics.hpp"
#include "kinematics/schedule_io.hpp"
#include "common/yaml_util.hpp"
#include "sim/simulator.hpp"

#include <bot_core/images_t.hpp>
#include <catch2/catch.hpp>
#include <lcm/lcm-cpp.hpp>
#include <stewart/leg_readings_t.hpp>
#include <stewart/measured_pose_t.hpp>
#include <stewart/pose_request_t.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sys/wait.h>

using namespace stewart;
using namespace stewart::sim;
namespace fs = std::filesystem;

namespace {

const std::string kConfig = std::string(STEWART_SOURCE_DIR) + "/config/rig.yaml";

struct Message {
  std::string channel;
  std::int64_t utime;
  std::vector<std::uint8_t> data;
};

class Capture final : public Transport {
 public:
  bool realTime() const override { return false; }
  bool publish(const std::string& ch, const std::uint8_t* d, int n, std::int64_t utime) override {
    msgs.push_back({ch, utime, std::vector<std::uint8_t>(d, d + n)});
    return true;
  }
  std::vector<Message> msgs;
};

fs::path tmpDir() {
  const fs::path d = fs::temp_directory_path() / ("stewart-sim-test-" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

int run(const std::string& args) {
  const std::string cmd = std::string(STEWART_BIN_DIR) + "/stewart-sim --config " + kConfig + " --quiet " + args;
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

std::map<std::string, std::vector<Message>> readLog(const std::string& path) {
  std::map<std::string, std::vector<Message>> out;
  lcm::LogFile log(path, "r");
  REQUIRE(log.good());
  for (const lcm::LogEvent* e = log.readNextEvent(); e; e = log.readNextEvent()) {
    const auto* p = static_cast<const std::uint8_t*>(e->data);
    out[e->channel].push_back({e->channel, e->timestamp, std::vector<std::uint8_t>(p, p + e->datalen)});
  }
  return out;
}

std::string fileBytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

}  // namespace

TEST_CASE("sim run loop: a pose request moves the platform - the readings settle at the nominal-IK legs") {
  SimConfig cfg = loadSimConfig(kConfig);
  cfg.images_hz = 2;  // few renders: this test is about the controller
  const Geometry nominal = loadGeometry(cfg.files.platform);
  TruthOptions to;
  to.seed = 4;
  const Truth truth = drawTruth(nominal, to);
  Simulator simulator(cfg, nominal, truth, 4);
  const Pose X{nominal.home.t + Vec3(20, -15, 10), Vec3(deg2rad(3), -deg2rad(2), deg2rad(4))};
  stewart::pose_request_t req{};
  req.calibration_id = "test";
  req.index = 0;
  req.total = 1;
  for (int i = 0; i < 3; ++i) {
    req.t_mm[i] = X.t[i];
    req.angles_rad[i] = X.angles[i];
  }
  std::vector<std::uint8_t> buf(static_cast<std::size_t>(req.getEncodedSize()));
  req.encode(buf.data(), 0, static_cast<int>(buf.size()));
  simulator.onPoseRequestMessage(buf.data(), static_cast<int>(buf.size()));

  Capture cap;
  std::atomic<bool> stop{false};
  RunOptions ro;
  ro.duration_s = 1.5;
  const RunStats st = simulator.run(cap, ro, stop);
  CHECK(st.stopped_by == "duration");
  CHECK(st.requests == 1);
  CHECK(st.refused == 0);

  std::vector<stewart::leg_readings_t> legs;
  int pairs = 0, truths = 0;
  stewart::measured_pose_t last_truth;
  for (const auto& m : cap.msgs) {
    if (m.channel == cfg.channels.legs) {
      legs.emplace_back();
      REQUIRE(legs.back().decode(m.data.data(), 0, static_cast<int>(m.data.size())) > 0);
    } else if (m.channel == cfg.channels.stereo) {
      bot_core::images_t im;
      REQUIRE(im.decode(m.data.data(), 0, static_cast<int>(m.data.size())) > 0);
      REQUIRE(im.n_images == 2);
      CHECK(im.image_types[0] == bot_core::images_t::LEFT);
      CHECK(im.images[1].width == 2048);
      CHECK(im.images[1].height == 1536);
      CHECK(im.images[0].pixelformat == bot_core::image_t::PIXEL_FORMAT_GRAY);
      CHECK(im.utime == m.utime);
      ++pairs;
    } else if (m.channel == cfg.ch_truth) {
      REQUIRE(last_truth.decode(m.data.data(), 0, static_cast<int>(m.data.size())) > 0);
      CHECK(last_truth.status == stewart::measured_pose_t::STATUS_TRUTH);
      ++truths;
    }
  }
  CHECK(legs.size() == 750);  // 500 Hz for 1.5 s
  CHECK(pairs == 3);          // t = 0, 0.5, 1.0 s
  CHECK(truths == 3);
  for (std::size_t k = 0; k < legs.size(); ++k) {
    CHECK(legs[k].seq == static_cast<std::int64_t>(k + 1));
    CHECK(legs[k].utime == cfg.epoch_us + static_cast<std::int64_t>(k) * 2000);
  }
  CHECK(legs.front().controller_state == stewart::leg_readings_t::STATE_MOVING);
  CHECK(legs.back().controller_state == stewart::leg_readings_t::STATE_HOLDING);
  const LegVector q_ik = inverseKinematics(nominal, X).q;
  for (int i = 0; i < kLegs; ++i) CHECK(std::abs(legs.back().q_mm[i] - q_ik[i]) < 0.0005 * 6 + 0.001);
  // The platform sits where the truth puts it: off the request by the geometric errors (mm-level).
  simulator.controller().step(0.0);
  const FkResult p = simulator.controller().truePose();
  REQUIRE(p.ok());
  const double off = (p.pose.t - X.t).norm();
  CHECK(off > 0.1);
  CHECK(off < 10.0);
}

TEST_CASE("stewart-sim --log: a log with the expected channels and counts - deterministic with the seed") {
  const fs::path d = tmpDir();
  const std::string truth = (d / "truth.yaml").string();
  REQUIRE(run("--write-truth " + truth + " --seed 3") == 0);
  REQUIRE(fs::exists(truth));
  const std::string a = (d / "a.lcm").string(), b = (d / "b.lcm").string(), c = (d / "c.lcm").string();
  const std::string common = " --truth " + truth + " --duration-s 0.5 --images-hz 10 ";
  REQUIRE(run(common + "--seed 7 --log " + a) == 0);
  const auto log = readLog(a);
  REQUIRE(log.count("STEWART_LEGS"));
  REQUIRE(log.count("STEWART_STEREO"));
  REQUIRE(log.count("STEWART_SIM_TRUTH"));
  CHECK(log.size() == 3);
  CHECK(log.at("STEWART_LEGS").size() == 250);
  CHECK(log.at("STEWART_STEREO").size() == 5);
  CHECK(log.at("STEWART_SIM_TRUTH").size() == 5);
  CHECK(log.at("STEWART_LEGS").front().utime == 1700000000000000);
  CHECK(log.at("STEWART_STEREO").back().utime == 1700000000000000 + 400000);
  bot_core::images_t im;
  const auto& m = log.at("STEWART_STEREO").front();
  REQUIRE(im.decode(m.data.data(), 0, static_cast<int>(m.data.size())) > 0);
  CHECK(im.utime == m.utime);
  CHECK(im.images[0].size == 2048 * 1536);

  // Same seed ⇒ the same bytes; another seed ⇒ other images and readings.
  REQUIRE(run(common + "--seed 7 --log " + b) == 0);
  REQUIRE(run(common + "--seed 8 --log " + c) == 0);
  const std::string A = fileBytes(a), B = fileBytes(b), C = fileBytes(c);
  CHECK(A.size() > 30'000'000);
  CHECK(A == B);
  CHECK(A != C);
  fs::remove_all(d);
}

TEST_CASE("stewart-sim --schedule: visits every pose - dwells - stops by itself at the end") {
  const fs::path d = tmpDir();
  const std::string truth = (d / "truth.yaml").string(), sched = (d / "schedule.yaml").string(),
                    out = (d / "s.lcm").string();
  REQUIRE(run("--write-truth " + truth + " --seed 5") == 0);
  const Geometry nominal = loadGeometry(std::string(STEWART_SOURCE_DIR) + "/config/platforms/reference.yaml");
  Schedule s;
  s.platform = nominal.name;
  s.calibration = {Pose{nominal.home.t + Vec3(10, 0, 0), Vec3::Zero()}};
  s.validation = {Pose{nominal.home.t + Vec3(0, 10, -10), Vec3(0, deg2rad(2), 0)}};
  std::ofstream(sched) << scheduleToYaml(s);
  REQUIRE(run("--truth " + truth + " --images-hz 2 --schedule " + sched + " --dwell-s 0.3 --log " + out) == 0);
  const auto log = readLog(out);
  const auto& legs = log.at("STEWART_LEGS");
  stewart::leg_readings_t first, last;
  REQUIRE(first.decode(legs.front().data.data(), 0, static_cast<int>(legs.front().data.size())) > 0);
  REQUIRE(last.decode(legs.back().data.data(), 0, static_cast<int>(legs.back().data.size())) > 0);
  CHECK(first.controller_state == stewart::leg_readings_t::STATE_MOVING);
  CHECK(last.controller_state == stewart::leg_readings_t::STATE_HOLDING);
  // Two moves of ≈ 10–15 mm at ≤ 50 mm/s plus two dwells of 0.3 s: about 1–2 s of readings.
  const double seconds = static_cast<double>(legs.back().utime - legs.front().utime) * 1e-6;
  CHECK(seconds > 0.6);
  CHECK(seconds < 3.0);
  const LegVector q = inverseKinematics(nominal, s.validation[0]).q;
  for (int i = 0; i < kLegs; ++i) CHECK(std::abs(last.q_mm[i] - q[i]) < 0.004);
  fs::remove_all(d);
}

TEST_CASE("stewart-sim refuses udpm outside a private network namespace and with ttl > 0") {
  if (const char* ns = std::getenv("STEWART_IN_NETNS"); ns && std::string(ns) == "1") {
    // Inside scripts/netns-run udpm with ttl=0 is allowed (ttl > 0 too, in a namespace of virtual links only).
  } else {
    CHECK(run("--truth x.yaml --lcm-url 'udpm://239.255.76.67:7667?ttl=0' --duration-s 0.1") == 3);
  }
  CHECK(run("--truth x.yaml --lcm-url 'udpm://239.255.76.67:7667?ttl=1' --duration-s 0.1") == 3);
}

TEST_CASE("stewart-sim stops cleanly within a second on SIGTERM and leaves a readable log") {
  const fs::path d = tmpDir();
  const std::string truth = (d / "truth.yaml").string(), out = (d / "t.lcm").string();
  REQUIRE(run("--write-truth " + truth + " --seed 2") == 0);
  const std::string sim = std::string(STEWART_BIN_DIR) + "/stewart-sim --config " + kConfig + " --quiet --truth " + truth +
                          " --images-hz 2 --duration-s 100000 --log " + out;
  // The shell reports how long the process took to exit after the signal (ms).
  const std::string stamp = (d / "stop_ms").string();
  // The signal comes once the simulator runs (its log holds readings: > 4 KiB), not after a fixed sleep: a loaded
  // machine (or the ASan build) takes longer than a second to start, and a signal during start-up tests nothing.
  const std::string cmd = "bash -c '" + sim + " & p=$!; for i in $(seq 600); do "
                          "[ $(stat -c %s " + out + " 2>/dev/null || echo 0) -gt 4096 ] && break; sleep 0.05; done; "
                          "t0=$(date +%s%N); kill -TERM $p; wait $p; rc=$?; "
                          "echo $(( ($(date +%s%N) - t0) / 1000000 )) $rc > " + stamp + "'";
  REQUIRE(std::system(cmd.c_str()) == 0);
  std::ifstream f(stamp);
  long stop_ms = -1;
  int rc = -1;
  f >> stop_ms >> rc;
  CHECK(rc == 0);
  CHECK(stop_ms >= 0);
  CHECK(stop_ms < 1000);
  const auto log = readLog(out);
  CHECK(log.count("STEWART_LEGS"));
  fs::remove_all(d);
}

TEST_CASE("rig.yaml sim: section: unknown and duplicate keys are warned with file:line ([R1] item 9)", "[sim][yaml]") {
  const std::string text = fileBytes(kConfig);
  REQUIRE(text.rfind("\nsim:\n") != std::string::npos);  // sim: is the last section: lines appended go into it
  const std::string path = "/tmp/stewart-test-rig-keys.yaml";
  std::ofstream(path) << text;
  {
    stewart::yaml::WarningCollector w;
    loadSimConfig(path);
    INFO(w.text());
    CHECK(w.messages().empty());  // the shipped rig.yaml's sim: section is clean
  }
  const auto n = static_cast<int>(std::count(text.begin(), text.end(), '\n'));
  std::ofstream(path) << text << "  legs_hz: 100\n  image_hz: 5\n";
  stewart::yaml::WarningCollector w;
  const SimConfig cfg = loadSimConfig(path);
  INFO(w.text());
  REQUIRE(w.messages().size() == 2);
  CHECK(w.messages()[0].rfind(path + ":" + std::to_string(n + 1) + ": sim.legs_hz: given twice", 0) == 0);
  CHECK(w.messages()[1].rfind(path + ":" + std::to_string(n + 2) + ": sim.image_hz: unknown key", 0) == 0);
  CHECK(cfg.legs_hz == 500);
  std::remove(path.c_str());
}
