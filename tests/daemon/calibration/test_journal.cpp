#include "daemon/calibration/journal.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sched.h>
#include <sys/mount.h>
#include <sys/stat.h>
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

// [R1] item 3: the disk fills while the journal is written (ENOSPC). No sample may be lost in memory,
// none written half (a torn line in the middle would make every later line unreadable on --resume),
// and writing resumes when space returns. A real full file system: a 64 KiB tmpfs in a private mount
// namespace (root only, as CI runs; elsewhere the case says so and passes nothing).
TEST_CASE("journal: a full disk keeps the entries in memory, never tears a line, and writes them when space returns", "[R1]") {
  if (::geteuid() != 0) {
    WARN("not root: cannot mount a small tmpfs; the full-disk case is not run here");
    return;
  }
  REQUIRE(::unshare(CLONE_NEWNS) == 0);
  REQUIRE(::mount(nullptr, "/", nullptr, MS_REC | MS_PRIVATE, nullptr) == 0);  // nothing leaks to the host
  const std::string dir = "/tmp/stewart-test-enospc";
  ::mkdir(dir.c_str(), 0755);
  REQUIRE(::mount("stewart-enospc", dir.c_str(), "tmpfs", 0, "size=64k") == 0);
  const std::string filler = dir + "/filler", path = dir + "/journal.jsonl";
  {
    std::ofstream f(filler, std::ios::binary);
    f << std::string(16 * 1024, 'x');
  }
  const JournalHeader h{"sched-abc", "reference", 200};
  std::vector<CapturedSample> loaded;
  std::vector<std::string> warn;
  Journal j;
  REQUIRE(j.open(path, h, loaded, warn).empty());
  int written = 0;
  std::string err;
  for (; written < 200; ++written) {
    err = j.append(sample(written));
    if (!err.empty()) break;
  }
  INFO(err);
  REQUIRE(written < 200);  // the disk filled
  CHECK(err.find("No space left on device") != std::string::npos);
  CHECK(err.find("1 entry kept in memory") != std::string::npos);
  for (int k = 1; k <= 3; ++k) CHECK_FALSE(j.append(sample(written + k)).empty());
  CHECK(j.pending() == 4);
  CHECK_FALSE(j.flush().empty());  // still full
  {  // the file ends on a whole line, and holds exactly the samples that were written
    std::ifstream in(path, std::ios::binary);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    REQUIRE_FALSE(text.empty());
    CHECK(text.back() == '\n');
    CHECK(std::count(text.begin(), text.end(), '\n') == written + 1);  // the header and the written samples
  }
  REQUIRE(::unlink(filler.c_str()) == 0);  // space returns
  CHECK(j.flush().empty());
  CHECK(j.pending() == 0);
  CHECK(j.append(sample(written + 4)).empty());
  j.close();
  Journal r;
  std::vector<CapturedSample> back;
  std::vector<std::string> w;
  REQUIRE(r.open(path, h, back, w).empty());
  CHECK(w.empty());  // no torn line anywhere
  REQUIRE(back.size() == static_cast<std::size_t>(written + 5));
  for (std::size_t i = 0; i < back.size(); ++i) {
    CHECK(back[i].index == static_cast<int>(i));  // in order, none twice, none lost
    CHECK(back[i].pose.mean.t == sample(static_cast<int>(i)).pose.mean.t);
  }
  r.close();
  ::umount2(dir.c_str(), MNT_DETACH);
}
