// The calibration side of stewart-calibd, live: its own thread, fed through a
// CalibrationFeed by the vision workers (measured pairs, in any order) and the
// receive thread (commands, other daemons' pose requests). The thread puts the
// pairs back into seq order (FrameReorder: losses counted in the heartbeat) and
// drives the CalibrationLoop with them, applies the loop's events (a finished
// identification) when the job wakes it, and keeps the loop's clock going:
// the records' utime (as in replay, and whatever clock the cameras keep: a log
// played back by lcm-logplayer carries the past's utimes); without pairs for a
// second that clock is carried on by the steady clock (minus the second) so
// timeouts and the status keep ticking; before the first pair only the
// heartbeat runs. No LCM here.
#pragma once

#include "daemon/calibration_feed.hpp"
#include "daemon/calibration_loop.hpp"
#include "daemon/reasons.hpp"

#include <functional>
#include <string>
#include <thread>

namespace stewart::daemon {

class CalibrationThread {
 public:
  struct Hooks {
    std::function<void(const char* thread)> inject;    ///< test seam: every iteration; may throw or stall
    std::function<void(const std::string& why)> fail;  ///< the thread failed: stop the daemon with this reason
  };
  /// `reasons`: where the re-ordering's losses are counted (the heartbeat's).
  CalibrationThread(CalibrationLoop& loop, int feed_capacity, ReasonCounters& reasons);
  ~CalibrationThread() { stop(); }
  CalibrationThread(const CalibrationThread&) = delete;
  CalibrationThread& operator=(const CalibrationThread&) = delete;

  void start(Hooks hooks);
  /// The thread drains what is queued, waits for a running identification, and ends. Idempotent.
  void stop();

  CalibrationFeed& feed() { return feed_; }
  const std::string& calibrationId() const { return loop_.calibrationId(); }

 private:
  void run();

  CalibrationLoop& loop_;
  CalibrationFeed feed_;
  FrameReorder reorder_{64};
  ReasonCounters& reasons_;
  Hooks hooks_;
  std::thread thread_;
};

}  // namespace stewart::daemon
