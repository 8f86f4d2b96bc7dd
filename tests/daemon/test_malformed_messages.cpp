// [R1] defect 1: one malformed message killed the daemon. lcm-gen's decode of a
// string whose length field is <= 0 throws std::length_error (assign(p, len - 1));
// the daemon's handlers did not catch it, and in --replay the same event failed
// the whole log. Every decode now goes through lcmio::decodeMessage: a counted,
// named refusal, and the pipeline goes on.
#include "daemon/daemon.hpp"
#include "daemon_test_support.hpp"
#include "daemon/message_out.hpp"
#include "daemon/replay.hpp"
#include "daemon/stage_factory.hpp"
#include "lcmtypes/decode.hpp"

#include <catch2/catch.hpp>
#include <lcm/lcm-cpp.hpp>
#include <spdlog/spdlog.h>
#include <stewart/command_t.hpp>
#include <stewart/leg_readings_t.hpp>

#include <atomic>
#include <cstring>
#include <fstream>
#include <filesystem>
#include <random>
#include <thread>
#include <vector>

using namespace stewart;
using namespace stewart::daemon;
namespace fs = std::filesystem;

namespace {

template <class Msg>
std::vector<std::uint8_t> encode(const Msg& m) {
  std::vector<std::uint8_t> b(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}

stewart::leg_readings_t legs(std::int64_t utime, std::int64_t seq) {
  stewart::leg_readings_t m;
  m.utime = utime;
  m.seq = seq;
  for (int i = 0; i < 6; ++i) m.q_mm[i] = 10.0 + i;
  m.controller_state = stewart::leg_readings_t::STATE_HOLDING;
  m.controller_message = "ok";
  return m;
}

void putInt32BE(std::vector<std::uint8_t>& b, std::size_t at, std::int32_t v) {
  const auto u = static_cast<std::uint32_t>(v);
  for (int i = 0; i < 4; ++i) b[at + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(u >> (24 - 8 * i));
}

// Offset of controller_message's length field: hash 8 + utime 8 + seq 8 + q 48 + state 1.
constexpr std::size_t kLegStringLen = 8 + 8 + 8 + 48 + 1;
// command_t: hash 8 + utime 8 + command 1, then argument's length.
constexpr std::size_t kCommandArgLen = 8 + 8 + 1;

/// The malformed leg messages of the defect: string length 0, -1, INT_MIN, and a
/// publisher with seven q values instead of six (its 7th double is read as the length).
std::vector<std::vector<std::uint8_t>> malformedLegs() {
  std::vector<std::vector<std::uint8_t>> out;
  for (std::int32_t len : {0, -1, -2147483647 - 1}) {
    auto b = encode(legs(1, 1));
    putInt32BE(b, kLegStringLen, len);
    out.push_back(b);
  }
  auto seven = encode(legs(1, 1));
  std::vector<std::uint8_t> extra(8, 0);  // a 7th q of 0.0: length field 0
  seven.insert(seven.begin() + static_cast<std::ptrdiff_t>(8 + 8 + 8 + 48), extra.begin(), extra.end());
  out.push_back(seven);
  return out;
}

std::vector<std::uint8_t> malformedCommand() {
  stewart::command_t c;
  c.utime = 1;
  c.command = stewart::command_t::COMMAND_SKIP_POSE;
  c.argument = "x";
  c.sender = "test";
  auto b = encode(c);
  putInt32BE(b, kCommandArgLen, 0);
  return b;
}

}  // namespace

TEST_CASE("decodeMessage: impossible length fields are Malformed, never an exception", "[daemon][bad-input][R1]") {
  stewart::leg_readings_t m;
  for (const auto& b : malformedLegs()) {
    // The raw lcm-gen decode is what used to escape the handlers.
    REQUIRE_NOTHROW(lcmio::decodeMessage(m, b.data(), b.size()));
    CHECK(lcmio::decodeMessage(m, b.data(), b.size()) == lcmio::DecodeStatus::Malformed);
  }
  stewart::command_t c;
  const auto cb = malformedCommand();
  CHECK(lcmio::decodeMessage(c, cb.data(), cb.size()) == lcmio::DecodeStatus::Malformed);
  // A message of another type, and a too-short one.
  CHECK(lcmio::decodeMessage(m, cb.data(), cb.size()) == lcmio::DecodeStatus::BadFingerprint);
  CHECK(lcmio::decodeMessage(m, cb.data(), 5) == lcmio::DecodeStatus::BadFingerprint);
  // Trailing bytes after a whole message: refused too (another layout, not this type).
  auto longer = encode(legs(7, 3));
  longer.push_back(0);
  CHECK(lcmio::decodeMessage(m, longer.data(), longer.size()) == lcmio::DecodeStatus::Malformed);
  // A good one still decodes.
  const auto good = encode(legs(7, 3));
  REQUIRE(lcmio::decodeMessage(m, good.data(), good.size()) == lcmio::DecodeStatus::Ok);
  CHECK(m.seq == 3);
  CHECK(m.controller_message == "ok");
}

TEST_CASE("decodeMessage: 20000 seeded mutations of leg and command messages never throw", "[daemon][bad-input][R1]") {
  std::mt19937_64 rng(17);
  stewart::command_t c0;
  c0.utime = 5;
  c0.command = stewart::command_t::COMMAND_ABORT;
  c0.argument = "operator";
  c0.sender = "console";
  const std::vector<std::vector<std::uint8_t>> seeds = {encode(legs(3, 4)), encode(c0)};
  int malformed = 0;
  for (int k = 0; k < 20000; ++k) {
    auto b = seeds[static_cast<std::size_t>(k % 2)];
    const int flips = 1 + static_cast<int>(rng() % 4);
    for (int f = 0; f < flips; ++f) b[8 + rng() % (b.size() - 8)] = static_cast<std::uint8_t>(rng());
    if (rng() % 4 == 0) b.resize(8 + rng() % (b.size() - 8));  // truncated too
    stewart::leg_readings_t m;
    stewart::command_t c;
    lcmio::DecodeStatus s = lcmio::DecodeStatus::Ok;
    REQUIRE_NOTHROW(s = k % 2 == 0 ? lcmio::decodeMessage(m, b.data(), b.size()) : lcmio::decodeMessage(c, b.data(), b.size()));
    malformed += s == lcmio::DecodeStatus::Malformed;
  }
  CHECK(malformed > 1000);  // the mutations did reach the length fields
}

TEST_CASE("daemon over memq: malformed leg and command messages are counted and the daemon goes on", "[daemon][bad-input][R1]") {
  spdlog::set_level(spdlog::level::err);
  DaemonConfig cfg = test::memqConfig();
  cfg.status_period_us = 100'000;
  lcm::LCM lcm("memq://");
  REQUIRE(lcm.good());
  // An idle calibration loop: the command channel is subscribed only with one.
  CalibrationSetup setup = test::setupOf(cfg, /*quick_schedule=*/true);
  setup.session_dir = test::freshTempDir("malformed-live").string();
  LcmOut out(lcm);
  CalibrationLoop loop(setup, out);
  REQUIRE(loop.open().empty());
  Daemon d(cfg, lcm, makeStageFactory(cfg), nullptr, &loop);
  d.start();
  std::atomic<bool> stop{false};
  std::thread rx([&] { d.receiveLoop(stop); });

  const auto bad_legs = malformedLegs();
  const auto bad_cmd = malformedCommand();
  const std::int64_t t0 = wallMicros();
  int good = 0;
  for (int k = 0; k < 20; ++k) {
    const auto& b = bad_legs[static_cast<std::size_t>(k) % bad_legs.size()];
    lcm.publish(cfg.channels.legs, b.data(), static_cast<unsigned>(b.size()));
    lcm.publish(cfg.channels.command, bad_cmd.data(), static_cast<unsigned>(bad_cmd.size()));
    const auto g = legs(t0 + k * 10'000, k + 1);
    lcm.publish(cfg.channels.legs, &g);
    ++good;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  stop = true;
  rx.join();  // before the fix: std::length_error escaped the handler and terminated the process
  d.shutdown();
  const Counters& c = d.counters();
  CHECK(c.leg_messages_in.load() == 20 + good);
  CHECK(c.leg_messages_rejected.load() == 20);
  CHECK(c.reasons.get(Reason::LegTruncated) == 20);
  CHECK(c.reasons.get(Reason::CommandInvalid) == 20);
}

TEST_CASE("replay: a malformed leg event is refused by name and the rest of the log is processed", "[daemon][bad-input][R1]") {
  spdlog::set_level(spdlog::level::err);
  const DaemonConfig cfg = test::memqConfig();
  const fs::path dir = test::freshTempDir("malformed-replay");
  const std::string log_path = (dir / "bad.lcm").string();
  const auto bad_legs = malformedLegs();
  const auto bad_cmd = malformedCommand();
  {
    lcm::LogFile log(log_path, "w");
    REQUIRE(log.good());
    auto write = [&](const std::string& ch, const std::vector<std::uint8_t>& b, std::int64_t t) {
      lcm::LogEvent ev;
      ev.timestamp = t;
      ev.channel = ch;
      ev.datalen = static_cast<int32_t>(b.size());
      ev.data = const_cast<std::uint8_t*>(b.data());
      REQUIRE(log.writeEvent(&ev) == 0);
    };
    const std::int64_t t0 = 1'765'000'000'000'000LL;
    for (int k = 0; k < 10; ++k) {
      write(cfg.channels.legs, encode(legs(t0 + k * 10'000, k + 1)), t0 + k * 10'000);
      if (k == 4) {
        write(cfg.channels.legs, bad_legs[0], t0 + k * 10'000 + 1);
        write(cfg.channels.command, bad_cmd, t0 + k * 10'000 + 2);
      }
    }
  }
  const CalibrationSetup setup = test::setupOf(cfg);
  ReplayOptions ro;
  ro.logs = {log_path};
  ro.out_dir = (dir / "out").string();
  ro.progress = false;
  const auto results = runReplay(cfg, setup, makeStageFactory(cfg), ro);
  REQUIRE(results.size() == 1);
  const auto& r = results[0];
  INFO(r.message);
  CHECK(r.message.find("internal error") == std::string::npos);
  CHECK(r.events == 12);  // every event was read, the ones after the bad one too
  CHECK(r.legs == 10);
  CHECK(r.bad_messages == 2);
  CHECK(r.message.find("2 message(s) refused (legs.truncated 1, command.invalid 1)") != std::string::npos);
  CHECK(r.message.find("no stereo pair in the log on STEWART_STEREO") != std::string::npos);  // not an empty reason
}

// [R1] defect 9: replay of an empty file gave no reason, a random file was "10000000 bytes of a torn last event".
TEST_CASE("replay: an empty file and a file of random bytes are said to be what they are", "[daemon][bad-input][R1]") {
  spdlog::set_level(spdlog::level::err);
  const DaemonConfig cfg = test::memqConfig();
  const fs::path dir = test::freshTempDir("replay-not-a-log");
  const std::string empty = (dir / "empty.lcm").string(), noise = (dir / "noise.lcm").string();
  { std::ofstream(empty, std::ios::binary); }
  {
    std::ofstream f(noise, std::ios::binary);
    std::mt19937_64 rng(3);
    for (int i = 0; i < 100000; ++i) f.put(static_cast<char>(rng() & 0xff));
  }
  const CalibrationSetup setup = test::setupOf(cfg);
  ReplayOptions ro;
  ro.logs = {empty, noise};
  ro.out_dir = (dir / "out").string();
  ro.progress = false;
  const auto results = runReplay(cfg, setup, makeStageFactory(cfg), ro);
  REQUIRE(results.size() == 2);
  CHECK_FALSE(results[0].ok);
  CHECK(results[0].message == "the file is empty: no LCM event to replay");
  CHECK_FALSE(results[1].ok);
  CHECK(results[1].message.find("not an LCM log: no event found in 100000 bytes") == 0);
}
