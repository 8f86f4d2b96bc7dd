// The hand-over to the calibration thread: the bounded event ring (frames overwritten
// oldest first when full, commands kept) and the seq re-ordering.
#include "daemon/calibration_feed.hpp"

#include <catch2/catch.hpp>

using namespace stewart::daemon;

namespace {
FrameRecord frame(std::int64_t seq) {
  FrameRecord r;
  r.seq = seq;
  r.utime = 1000 * seq;
  r.reason = "r" + std::to_string(seq);
  return r;
}
}  // namespace

TEST_CASE("calibration feed: a full ring drops its oldest frame event, never a command") {
  CalibrationFeed feed(3);
  feed.pushFrame(frame(1));
  feed.pushCommand(0, "go", "test");
  feed.pushFrame(frame(2));
  feed.pushFrame(frame(3));  // full: frame 1 goes
  CHECK(feed.overwritten() == 1);
  FeedEvent e;
  REQUIRE(feed.pop(e, 1000));
  CHECK(e.kind == FeedEvent::Kind::Command);
  CHECK(e.argument == "go");
  REQUIRE(feed.pop(e, 1000));
  CHECK((e.kind == FeedEvent::Kind::Frame && e.frame.seq == 2 && e.frame.reason == "r2"));
  REQUIRE(feed.pop(e, 1000));
  CHECK(e.frame.seq == 3);
  CHECK_FALSE(feed.pop(e, 1000));
  feed.stop();
  feed.pushFrame(frame(4));
  CHECK_FALSE(feed.pop(e, 1000));
}

TEST_CASE("frame reorder: records come out in seq order, a gap too far behind counts as lost") {
  FrameReorder reorder(4);
  std::vector<std::int64_t> out;
  auto emit = [&](const FrameRecord& r) { out.push_back(r.seq); };
  for (std::int64_t s : {2, 1, 3, 5, 4}) reorder.put(frame(s), emit);
  CHECK(out == std::vector<std::int64_t>{1, 2, 3, 4, 5});
  // seq 6 never comes: once a record is 4 ahead of it, it is given up.
  for (std::int64_t s : {7, 8, 9, 10}) reorder.put(frame(s), emit);
  CHECK(out == std::vector<std::int64_t>{1, 2, 3, 4, 5, 7, 8, 9, 10});
  CHECK(reorder.lost() == 1);
  reorder.put(frame(6), emit);  // too late now
  CHECK(reorder.late() == 1);
}
