// The replay's log reader (daemon/log_reader): the mapped reader against LCM's own on clean,
// damaged, truncated, empty and foreign files, and files that grow or shrink while mapped.
#include "daemon/log_reader.hpp"

#include "daemon_test_support.hpp"

#include <catch2/catch.hpp>
#include <lcm/lcm-cpp.hpp>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace stewart::daemon;

namespace {

using Bytes = std::vector<unsigned char>;

struct Ev {
  std::int64_t eventnum, timestamp;
  std::string channel;
  Bytes data;
  bool operator==(const Ev& o) const {
    return eventnum == o.eventnum && timestamp == o.timestamp && channel == o.channel && data == o.data;
  }
};

/// `n` events of seeded sizes (0 to `max_data` bytes) on a few channels, written by LCM's writer.
Bytes lcmLog(const fs::path& path, int n, std::size_t max_data, unsigned seed) {
  std::mt19937 rng(seed);
  {
    lcm::LogFile out(path.string(), "w");
    REQUIRE(out.good());
    for (int i = 0; i < n; ++i) {
      Bytes d(rng() % (max_data + 1));
      for (auto& b : d) b = static_cast<unsigned char>(rng());
      lcm::LogEvent e;
      e.timestamp = 1'000'000 + 50'000 * i;
      e.channel = i % 3 == 0 ? "STEWART_STEREO" : i % 3 == 1 ? "STEWART_LEGS" : "C";
      e.datalen = static_cast<std::int32_t>(d.size());
      e.data = d.data();
      REQUIRE(out.writeEvent(&e) == 0);
    }
  }
  std::ifstream in(path, std::ios::binary);
  return Bytes(std::istreambuf_iterator<char>(in), {});
}

void writeBytes(const fs::path& path, const Bytes& b, std::ios::openmode mode = std::ios::trunc) {
  std::ofstream out(path, std::ios::binary | mode);
  out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

std::vector<Ev> readAll(LogReader& r) {
  std::vector<Ev> out;
  while (const lcm::LogEvent* e = r.next()) {
    const auto* p = static_cast<const unsigned char*>(e->data);
    out.push_back({e->eventnum, e->timestamp, e->channel, Bytes(p, p + e->datalen)});
  }
  return out;
}

void requireSameDamage(const LogDamage& a, const LogDamage& b) {
  CHECK(a.good_end == b.good_end);
  CHECK(a.first_gap_at == b.first_gap_at);
  CHECK(a.skipped_bytes == b.skipped_bytes);
  CHECK(a.resyncs == b.resyncs);
  CHECK(a.lost_events == b.lost_events);
  CHECK(a.shrank_to == b.shrank_to);
}

/// Both readers on `path`: the same events, the same damage; returns the events.
std::vector<Ev> bothAgree(const fs::path& path) {
  LogReader lcm_reader(path.string(), 4, LogReader::Source::Lcm);
  LogReader mapped(path.string());
  REQUIRE(lcm_reader.good());
  REQUIRE(mapped.good());
  CHECK(mapped.mapped() == (fs::file_size(path) > 0));
  const std::vector<Ev> a = readAll(lcm_reader), b = readAll(mapped);
  CHECK(a.size() == b.size());
  CHECK(a == b);
  requireSameDamage(lcm_reader.damage(), mapped.damage());
  CHECK(mapped.position() == mapped.damage().good_end);
  return b;
}

}  // namespace

TEST_CASE("log reader: the mapped reader reads what LCM's reader reads, clean and damaged", "[daemon][replay][V3]") {
  const fs::path dir = test::freshTempDir("log-reader");
  const fs::path clean_path = dir / "clean.lcm", path = dir / "mutated.lcm";
  const Bytes clean = lcmLog(clean_path, 60, 3000, 11);
  const std::vector<Ev> events = bothAgree(clean_path);
  REQUIRE(events.size() == 60);
  CHECK(events.back().eventnum == 59);

  // 300 seeded mutations: overwritten stretches (headers, lengths, sync words), inserted junk, cuts,
  // junk before the first event, 1–3 bytes after the last, sync words planted inside the data.
  std::mt19937 rng(7);
  int damaged = 0;
  for (int trial = 0; trial < 300; ++trial) {
    Bytes b = clean;
    const int kind = trial % 6;
    const auto at = [&] { return rng() % b.size(); };
    if (kind == 0) {
      for (int k = 0, n = 1 + static_cast<int>(rng() % 3); k < n; ++k) {
        const std::size_t p = at();
        for (std::size_t i = p; i < std::min(b.size(), p + 1 + rng() % 40); ++i) b[i] = static_cast<unsigned char>(rng());
      }
    } else if (kind == 1) {
      Bytes junk(1 + rng() % 100);
      for (auto& x : junk) x = static_cast<unsigned char>(rng());
      b.insert(b.begin() + static_cast<long>(at()), junk.begin(), junk.end());
    } else if (kind == 2) {
      b.resize(at());
    } else if (kind == 3) {
      Bytes junk(rng() % 30);
      for (auto& x : junk) x = static_cast<unsigned char>(rng());
      b.insert(b.begin(), junk.begin(), junk.end());
    } else if (kind == 4) {
      for (std::size_t k = 0, n = 1 + rng() % 3; k < n; ++k) b.push_back(static_cast<unsigned char>(rng()));
    } else {
      const std::size_t p = at();
      const unsigned char sync[4] = {0xED, 0xA1, 0xDA, 0x01};
      for (std::size_t i = 0; i < 4 && p + i < b.size(); ++i) b[p + i] = sync[i];
    }
    writeBytes(path, b);
    INFO("trial " << trial << " (kind " << kind << ")");
    const std::vector<Ev> got = bothAgree(path);
    damaged += got != events;
  }
  CHECK(damaged >= 150);  // the mutations did change what was read (1–3 bytes after the last event do not)
}

TEST_CASE("log reader: empty, foreign, missing and directory paths", "[daemon][replay][V3]") {
  const fs::path dir = test::freshTempDir("log-reader-odd");
  { std::ofstream(dir / "empty.lcm", std::ios::binary); }
  Bytes noise(100000);
  std::mt19937 rng(3);
  for (auto& x : noise) x = static_cast<unsigned char>(rng());
  writeBytes(dir / "noise.lcm", noise);
  for (const char* name : {"empty.lcm", "noise.lcm"}) {
    INFO(name);
    CHECK(bothAgree(dir / name).empty());
    LogReader r((dir / name).string());
    CHECK(readAll(r).empty());
    CHECK(r.damage().good_end == 0);
    CHECK(r.damage().resyncs == 0);
  }
  CHECK_FALSE(LogReader((dir / "missing.lcm").string()).good());
  LogReader d(dir.string());  // not a regular file: LCM's reader, which finds nothing
  CHECK_FALSE(d.mapped());
  CHECK(readAll(d).empty());
}

TEST_CASE("log reader: a file that grows while mapped is read to its end, as LCM reads the whole file", "[daemon][replay][V3]") {
  const fs::path dir = test::freshTempDir("log-reader-grow");
  const fs::path full_path = dir / "full.lcm", path = dir / "growing.lcm";
  const Bytes full = lcmLog(full_path, 40, 20000, 5);
  LogReader whole(full_path.string(), 4, LogReader::Source::Lcm);
  const std::vector<Ev> expected = readAll(whole);
  REQUIRE(expected.size() == 40);
  // Cut where a writer may stand: inside a header, inside the data, 2 bytes after an event, on an
  // event boundary; and read 0 or 5 events before the rest is written.
  std::vector<long> ends;
  MappedEvent e;
  for (long at = 0; parseEventAt(full.data(), static_cast<long>(full.size()), at, e) == Parse::Event; at = e.end)
    ends.push_back(e.end);
  REQUIRE(ends.size() == 39);
  std::mt19937 rng(9);
  for (int trial = 0; trial < 24; ++trial) {
    const auto end = static_cast<std::size_t>(ends[10 + rng() % 20]);
    const std::size_t cut = trial % 4 == 3 ? end : trial % 4 == 2 ? end + 2 : full.size() / 4 + rng() % (full.size() / 2);
    writeBytes(path, Bytes(full.begin(), full.begin() + static_cast<long>(cut)));
    LogReader r(path.string());
    REQUIRE(r.mapped());
    std::vector<Ev> got;
    const int before = trial % 2 == 0 ? 0 : 5;
    for (int i = 0; i < before; ++i) {
      const lcm::LogEvent* e = r.next();
      REQUIRE(e);
      const auto* p = static_cast<const unsigned char*>(e->data);
      got.push_back({e->eventnum, e->timestamp, e->channel, Bytes(p, p + e->datalen)});
    }
    writeBytes(path, Bytes(full.begin() + static_cast<long>(cut), full.end()), std::ios::app);
    for (const Ev& e : readAll(r)) got.push_back(e);
    INFO("cut at " << cut << " of " << full.size());
    CHECK(got == expected);
    requireSameDamage(r.damage(), whole.damage());
  }
}

TEST_CASE("log reader: a file truncated while mapped reads as zeros past its end, no SIGBUS", "[daemon][replay][V3]") {
  const fs::path dir = test::freshTempDir("log-reader-shrink");
  const fs::path path = dir / "shrinking.lcm";
  const Bytes full = lcmLog(path, 24, 1 << 20, 13);
  LogReader r(path.string());
  REQUIRE(r.mapped());
  std::vector<std::shared_ptr<const void>> held;
  std::vector<std::pair<const unsigned char*, std::int32_t>> data;
  for (int i = 0; i < 8; ++i) {
    const lcm::LogEvent* e = r.next();
    REQUIRE(e);
    data.emplace_back(static_cast<const unsigned char*>(e->data), e->datalen);
    held.push_back(r.take());
  }
  const auto cut = static_cast<std::uintmax_t>(r.position() / 2);
  fs::resize_file(path, cut);
  // The held events: what is still in the file reads as it was, what is past the new end as zeros.
  const unsigned char* data0 = data.front().first;
  const std::uintmax_t data0_offset = 4 + 8 + 8 + 4 + 4 + std::string("STEWART_STEREO").size();  // event 0's data
  std::int64_t past = 0, kept = 0;
  for (const auto& [p, n] : data) {
    for (std::int32_t i = 0; i < n; i += 509) {
      const std::uintmax_t offset = static_cast<std::uintmax_t>(p + i - data0) + data0_offset;
      if (offset < cut) {
        CHECK(p[i] == full[static_cast<std::size_t>(offset)]);
        ++kept;
      } else {
        CHECK(p[i] == 0);
        ++past;
      }
    }
  }
  CHECK(kept > 0);
  CHECK(past > 0);
  // Reading on finds no further event and says why.
  const std::vector<Ev> rest = readAll(r);
  CHECK(rest.empty());
  CHECK(r.damage().shrank_to == static_cast<long>(cut));
}
