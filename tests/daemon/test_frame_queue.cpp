// daemon/frame_queue: bounded, drops the oldest pair when full, never runs out
// of slots, releases consumers on stop.
#include "daemon/frame_queue.hpp"

#include <catch2/catch.hpp>

#include <thread>

using namespace stewart::daemon;

TEST_CASE("a full stereo queue drops the oldest pair and counts it", "[daemon][queue]") {
  FrameQueue q(3, 1, 32, 16);
  for (int i = 1; i <= 5; ++i) {
    StereoFrame* f = q.acquire();
    REQUIRE(f != nullptr);
    CHECK(f->left.rows == 16);
    CHECK(f->left.cols == 32);
    f->seq = i;
    q.push(f);
  }
  CHECK(q.depth() == 3);
  CHECK(q.dropped() == 2);
  StereoFrame* f = q.pop();
  CHECK(f->seq == 3);  // 1 and 2 were dropped
  // With one frame held by the consumer, the producer still finds slots.
  for (int i = 6; i <= 20; ++i) {
    StereoFrame* g = q.acquire();
    REQUIRE(g != nullptr);
    g->seq = i;
    q.push(g);
  }
  CHECK(q.depth() == 3);
  CHECK(q.dropped() == 2 + 14);  // i = 6 fills the queue again, 7 … 20 each drop one
  q.release(f);
}

TEST_CASE("stop() wakes a waiting consumer", "[daemon][queue]") {
  FrameQueue q(2, 1, 8, 8);
  StereoFrame* got = reinterpret_cast<StereoFrame*>(1);
  std::thread t([&] { got = q.pop(); });
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  q.stop();
  t.join();
  CHECK(got == nullptr);
}
