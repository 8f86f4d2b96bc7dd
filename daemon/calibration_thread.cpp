#include "daemon/calibration_thread.hpp"

#include "daemon/clock.hpp"
#include "daemon/thread_guard.hpp"

#include <algorithm>

namespace stewart::daemon {

CalibrationThread::CalibrationThread(CalibrationLoop& loop, int feed_capacity, ReasonCounters& reasons)
    : loop_(loop), feed_(feed_capacity), reasons_(reasons) {}

void CalibrationThread::start(Hooks hooks) {
  if (thread_.joinable()) return;
  hooks_ = std::move(hooks);
  loop_.setEventWake([this] { feed_.pushWake(); });
  thread_ = std::thread([this] { runGuarded("calibration", [this] { run(); }, hooks_.fail); });
}

void CalibrationThread::stop() {
  feed_.stop();
  if (!thread_.joinable()) return;
  thread_.join();
  // After a fault the thread may have left a job running: its result is applied here, and then
  // nothing calls back into this object any more.
  loop_.finishIdentification();
  loop_.setEventWake(nullptr);
}

void CalibrationThread::run() {
  FeedEvent ev;
  ev.frame.reason.reserve(256);
  std::int64_t last_utime = -1, last_frame_wall = steadyMicros();
  for (;;) {
    if (hooks_.inject) hooks_.inject("calibration");
    const bool got = feed_.pop(ev, 100000);
    if (!got || last_utime < 0) loop_.heartbeat(wallMicros());
    if (!got) {
      if (feed_.stopped()) break;
      const std::int64_t silent = steadyMicros() - last_frame_wall;
      if (last_utime >= 0) loop_.camerasSilent(silent);
      if (last_utime >= 0 && silent > 1'000'000) loop_.tick(last_utime + silent - 1'000'000);
      continue;
    }
    if (ev.kind == FeedEvent::Kind::Wake) {
      loop_.deliverEvents();
      continue;
    }
    if (ev.kind == FeedEvent::Kind::Command) {
      loop_.onCommand(ev.command, ev.argument, ev.sender, last_utime);
      continue;
    }
    reorder_.put(ev.frame, [&](const FrameRecord& r) {
      loop_.onFrame(r);
      last_utime = std::max(last_utime, r.utime);
    });
    // Losses between the workers and the loop, in the heartbeat (DESIGN: counted, reported).
    reasons_.set(Reason::CalibrationFrameLost, reorder_.lost());
    reasons_.set(Reason::CalibrationFrameLate, reorder_.late());
    last_frame_wall = steadyMicros();
  }
  loop_.finishIdentification();
}

}  // namespace stewart::daemon
