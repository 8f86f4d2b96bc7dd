// daemon/leg_buffer: ordering, interpolation to image utimes, and the bad leg
// inputs of issue [D1] (NaN/inf, duplicated and out-of-order seq).
#include "daemon/leg_buffer.hpp"

#include <catch2/catch.hpp>

#include <limits>

using namespace stewart::daemon;

namespace {
LegSample sample(std::int64_t utime, std::int64_t seq, double q) {
  LegSample s;
  s.utime = utime;
  s.seq = seq;
  s.q = stewart::LegVector::Constant(q);
  s.q(5) = -q;
  return s;
}
}  // namespace

TEST_CASE("leg readings are interpolated linearly to an image's utime", "[daemon][legs]") {
  LegBuffer b(16);
  REQUIRE(b.push(sample(1000, 1, 10.0)).accepted);
  REQUIRE(b.push(sample(2000, 2, 20.0)).accepted);
  REQUIRE(b.push(sample(4000, 3, 0.0)).accepted);
  LegLookup l = b.at(1250, 0);
  CHECK(l.status == LegLookupStatus::Interpolated);
  CHECK(l.q(0) == Approx(12.5));
  CHECK(l.q(5) == Approx(-12.5));
  l = b.at(3000, 0);
  CHECK(l.q(0) == Approx(10.0));
  CHECK(b.at(500, 100000).status == LegLookupStatus::Unavailable);  // before the first reading
  l = b.at(4500, 1000);                                               // held within the limit
  CHECK(l.status == LegLookupStatus::Held);
  CHECK(l.q(0) == Approx(0.0));
  CHECK(b.at(6000, 1000).status == LegLookupStatus::Unavailable);  // too long after the newest
}

TEST_CASE("NaN and inf leg readings are refused", "[daemon][legs][bad-input]") {
  LegBuffer b(16);
  LegSample s = sample(1000, 1, 1.0);
  s.q(2) = std::numeric_limits<double>::quiet_NaN();
  LegPushResult r = b.push(s);
  CHECK_FALSE(r.accepted);
  CHECK(r.reason == Reason::LegNonFinite);
  s.q(2) = -std::numeric_limits<double>::infinity();
  CHECK(b.push(s).reason == Reason::LegNonFinite);
  CHECK(b.size() == 0);
}

TEST_CASE("duplicated seq is refused while out-of-order seq is kept in utime order", "[daemon][legs][bad-input]") {
  LegBuffer b(16);
  REQUIRE(b.push(sample(1000, 1, 1.0)).accepted);
  REQUIRE(b.push(sample(3000, 3, 3.0)).accepted);
  LegPushResult dup = b.push(sample(3000, 3, 3.0));
  CHECK_FALSE(dup.accepted);
  CHECK(dup.reason == Reason::LegDuplicateSeq);
  LegPushResult late = b.push(sample(2000, 2, 2.0));  // seq 2 arrives after seq 3
  CHECK(late.accepted);
  CHECK(late.reason == Reason::LegOutOfOrderSeq);
  CHECK(b.size() == 3);
  CHECK(b.at(2000, 0).q(0) == Approx(2.0));
  CHECK(b.at(1500, 0).q(0) == Approx(1.5));  // interpolated between seq 1 and the late seq 2
  CHECK(b.push(sample(1000, 1, 1.0)).reason == Reason::LegDuplicateSeq);  // an old seq seen before
}

TEST_CASE("a full ring overwrites its oldest reading and says so", "[daemon][legs]") {
  LegBuffer b(4);
  for (int i = 1; i <= 4; ++i) CHECK_FALSE(b.push(sample(i * 1000, i, i)).overwrote_oldest);
  CHECK(b.push(sample(5000, 5, 5)).overwrote_oldest);
  CHECK(b.size() == 4);
  CHECK(b.at(1500, 0).status == LegLookupStatus::Unavailable);
  CHECK(b.at(4500, 0).q(0) == Approx(4.5));
}

// [R1] defect 3: a controller restart (seq 1, 2, … again, clock going on) used to be refused as
// duplicate_seq until the new seq passed the old newest one (~65 s at 500 Hz with a full ring).
TEST_CASE("a publisher restart starts a new epoch: its readings are kept at once", "[daemon][legs][R1]") {
  LegBuffer b(64);
  for (int k = 1; k <= 64; ++k) REQUIRE(b.push(sample(1000 * k, k, k)).accepted);  // ring full
  // The controller restarts 0.5 s later: seq counts from 1 again.
  const std::int64_t t = 64'000 + 500'000;
  const LegPushResult first = b.push(sample(t, 1, 100.0));
  CHECK(first.accepted);
  CHECK(first.reason == Reason::LegPublisherRestart);
  CHECK(b.epochs() == 1);
  for (int k = 2; k <= 10; ++k) {
    const LegPushResult r = b.push(sample(t + 1000 * (k - 1), k, 100.0 + k));
    CHECK(r.accepted);
    CHECK(r.reason == Reason::None);
  }
  CHECK(b.size() == 10);
  // Pairs of the new epoch interpolate between its readings.
  const LegLookup l = b.at(t + 1500, 0);
  CHECK(l.status == LegLookupStatus::Interpolated);
  CHECK(l.q(0) == Approx(102.5));
  // A duplicate within the new epoch is still a duplicate.
  CHECK(b.push(sample(t + 9000, 10, 110.0)).reason == Reason::LegDuplicateSeq);
}

// [R1] defect 4: a backwards clock with a full ring made the ring evict the newest readings
// (the smallest utime is the newest after the jump) until the clock passed the old newest utime.
TEST_CASE("a clock jumping backwards starts a new epoch instead of sorting behind the past", "[daemon][legs][R1]") {
  LegBuffer b(32, 1'000'000);
  const std::int64_t t0 = 100'000'000;
  for (int k = 0; k < 32; ++k) REQUIRE(b.push(sample(t0 + 2000 * k, k + 1, k)).accepted);
  const std::int64_t back = t0 - 60'000'000;  // NTP steps the clock back by a minute; seq goes on
  const LegPushResult r = b.push(sample(back, 33, 50.0));
  CHECK(r.accepted);
  CHECK(r.reason == Reason::LegClockBackwards);
  for (int k = 1; k < 40; ++k) REQUIRE(b.push(sample(back + 2000 * k, 33 + k, 50.0 + k)).accepted);
  CHECK(b.epochs() == 1);
  // Readings around the new clock are usable at once.
  const LegLookup l = b.at(back + 2000 * 30 + 1000, 0);
  REQUIRE(l.status == LegLookupStatus::Interpolated);
  CHECK(l.q(0) == Approx(80.5));
  const LegLookup h = b.at(back + 2000 * 39 + 500, 1000);
  CHECK(h.status == LegLookupStatus::Held);
  // Network-late readings (milliseconds) are still only late, not a new epoch.
  LegBuffer c(16, 1'000'000);
  REQUIRE(c.push(sample(10'000, 1, 1)).accepted);
  REQUIRE(c.push(sample(30'000, 3, 3)).accepted);
  const LegPushResult late = c.push(sample(20'000, 2, 2));
  CHECK(late.accepted);
  CHECK(late.reason == Reason::LegOutOfOrderSeq);
  CHECK(c.epochs() == 0);
}
