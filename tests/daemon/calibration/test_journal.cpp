#include "daemon/calibration/journal.hpp"

#include <catch2/catch.hpp>

#include <cstdio>
#include <fstream>
#include <unistd.h>

using namespace stewart;
using namespace stewart::daemon;

namespace {
CapturedSample sample(int i) {
  CapturedSample s;
  s.index = i;
  s.validation = i % 3 == 2;
  s.utime = 1000000 + i;
  s.q = LegVector::LinSpaced(i, i + 5.5);
  s.pose.mean.t = Vec3(i, 2.0 / 3.0, 520);
  s.pose.mean.angles = Vec3(0.01 * i, -0.02, 1.0 / 7.0);
  s.pose.covariance = Mat6::Identity() * (1e-4 + i);
  s.pose.used = 10;
  s.pose.ok = true;
  return s;
}
std::string tmp() {
  char d[] = "/tmp/stewart-journal-XXXXXX";
  REQUIRE(::mkdtemp(d));
  return std::string(d) + "/samples.jsonl";
}
}  // namespace

TEST_CASE("journal: samples survive a restart bit for bit") {
  const std::string path = tmp();
  const JournalHeader h{"sched-abc", "reference", 10};
  std::vector<CapturedSample> loaded;
  std::vector<std::string> warn;
  {
    Journal j;
    REQUIRE(j.open(path, h, loaded, warn).empty());
    CHECK(loaded.empty());
    for (int i = 0; i < 4; ++i) REQUIRE(j.append(sample(i)).empty());
  }
  Journal j2;
  REQUIRE(j2.open(path, h, loaded, warn).empty());
  REQUIRE(loaded.size() == 4);
  CHECK(warn.empty());
  CHECK(loaded[3].q == sample(3).q);
  CHECK(loaded[3].pose.mean.t == sample(3).pose.mean.t);
  CHECK(loaded[3].pose.mean.angles == sample(3).pose.mean.angles);
  CHECK(loaded[2].validation);
  CHECK(loaded[1].pose.covariance == sample(1).pose.covariance);
  REQUIRE(j2.append(sample(4)).empty());
}

TEST_CASE("journal: a torn last line is dropped, another session is refused") {
  const std::string path = tmp();
  const JournalHeader h{"sched-abc", "reference", 10};
  std::vector<CapturedSample> loaded;
  std::vector<std::string> warn;
  {
    Journal j;
    REQUIRE(j.open(path, h, loaded, warn).empty());
    REQUIRE(j.append(sample(0)).empty());
    REQUIRE(j.append(sample(1)).empty());
  }
  {  // power cut in the middle of the third line
    std::ofstream out(path, std::ios::app);
    out << sampleToJsonLine(sample(2)).substr(0, 40);
  }
  Journal j;
  REQUIRE(j.open(path, h, loaded, warn).empty());
  CHECK(loaded.size() == 2);
  REQUIRE(warn.size() == 1);
  CHECK(warn[0].find("torn") != std::string::npos);
  REQUIRE(j.append(sample(2)).empty());
  j.close();
  warn.clear();
  REQUIRE(j.open(path, h, loaded, warn).empty());
  CHECK(loaded.size() == 3);
  CHECK(warn.empty());
  j.close();

  const std::string err = j.open(path, JournalHeader{"other-schedule", "reference", 10}, loaded, warn);
  CHECK(err.find("another session") != std::string::npos);

  {  // corruption in the middle is an error, not silently skipped
    std::ofstream out(path, std::ios::app);
    out << "garbage\n" << sampleToJsonLine(sample(5));
  }
  CHECK(j.open(path, h, loaded, warn).find("corrupt") != std::string::npos);
}
