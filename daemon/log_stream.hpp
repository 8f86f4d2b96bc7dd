// LCM's own event-log reader (lcm_eventlog_read_next_event: one allocation and one
// read per event) on a thread of its own, a few events ahead of the replay. The
// replay's reader (log_reader.hpp) uses it where a mapping is not the right tool:
// a file that is not a regular file (a pipe), one that cannot be mapped, and the
// part of a file written after it was mapped (a log still being written).
//
// Damage: LCM stops at a bad event header; the reader then goes on at the next sync
// word after the last whole event (LogDamageState, log_damage.hpp).
#pragma once

#include "daemon/log_damage.hpp"

#include <lcm/lcm-cpp.hpp>

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

struct _lcm_eventlog_t;
struct _lcm_eventlog_event_t;

namespace stewart::daemon {

class LcmStreamReader {
 public:
  /// Opens `path` (check good()) at byte `from`, going on from `state` (the events read before
  /// `from`), and starts reading up to `depth` events ahead. `resync_first`: there is no event at
  /// `from`; the first thing to do is the search for the next sync word after state's good end.
  LcmStreamReader(const std::string& path, std::size_t depth, long from = 0, const LogDamageState& state = {},
                  bool resync_first = false);
  ~LcmStreamReader();
  LcmStreamReader(const LcmStreamReader&) = delete;
  LcmStreamReader& operator=(const LcmStreamReader&) = delete;

  bool good() const { return log_ != nullptr; }
  /// The next event, valid until the next call; nullptr at the end of the file.
  const lcm::LogEvent* next();
  /// Keeps the event next() returned alive beyond the next call.
  std::shared_ptr<const void> take();
  long position() const { return position_.load(std::memory_order_relaxed); }
  /// Size of the file when it was opened.
  long size() const { return size_; }
  LogDamageState state() const;

 private:
  void readLoop();
  _lcm_eventlog_event_t* readOne();

  _lcm_eventlog_t* log_ = nullptr;
  std::size_t depth_;
  long size_ = 0;
  std::atomic<long> position_{0};
  LogDamageState state_;  ///< written by the reader thread under mutex_
  bool resync_first_;

  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<_lcm_eventlog_event_t*> queue_;
  bool eof_ = false, stop_ = false;
  _lcm_eventlog_event_t* current_ = nullptr;  ///< handed out by next(), freed at the following call
  lcm::LogEvent out_;
  std::thread thread_;
};

}  // namespace stewart::daemon
