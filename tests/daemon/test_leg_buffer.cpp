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
