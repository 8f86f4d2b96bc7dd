// The LCM log reader of `stewart-calibd --replay`: LCM's own C event-log reader
// (lcm_eventlog_read_next_event: one allocation and one read per event) on a
// thread of its own, a few events ahead of the replay, so that reading the file
// overlaps the measurement ([V3] item 4: replay speed). The events come out in
// the file's order; the result of a replay does not depend on the thread.
//
// Damage: LCM stops at a bad event header; the reader then looks for the next
// sync word (0xEDA1DA01) after the last whole event and goes on from there,
// counting the bytes it skipped and the event numbers that never came.
#pragma once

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

struct LogDamage {
  long good_end = 0;              ///< file offset after the last whole event
  long first_gap_at = -1;         ///< offset of the first damage (-1: none)
  std::int64_t skipped_bytes = 0; ///< bytes skipped to resynchronise
  int resyncs = 0;                ///< places where it resynchronised
  std::int64_t lost_events = 0;   ///< event numbers that never came
};

class LogReader {
 public:
  /// Opens `path` (check good()) and starts reading up to `depth` events ahead.
  explicit LogReader(const std::string& path, std::size_t depth = 4);
  ~LogReader();
  LogReader(const LogReader&) = delete;
  LogReader& operator=(const LogReader&) = delete;

  bool good() const { return log_ != nullptr; }
  /// The next event, valid until the next call; nullptr at the end of the file.
  const lcm::LogEvent* next();
  /// Keeps the event next() returned alive beyond the next call (its data stays valid as long
  /// as the returned handle does).
  std::shared_ptr<const void> take();
  /// Bytes of the file read so far (progress).
  long position() const { return position_.load(std::memory_order_relaxed); }
  /// What the reader skipped; complete once next() returned nullptr.
  LogDamage damage() const;

 private:
  void readLoop();
  _lcm_eventlog_event_t* readOne();

  std::string path_;
  _lcm_eventlog_t* log_ = nullptr;
  std::size_t depth_;
  long size_ = 0;
  std::atomic<long> position_{0};
  LogDamage damage_;  ///< written by the reader thread under mutex_
  std::int64_t last_eventnum_ = -1;

  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<_lcm_eventlog_event_t*> queue_;
  bool eof_ = false, stop_ = false;
  _lcm_eventlog_event_t* current_ = nullptr;  ///< handed out by next(), freed at the following call
  lcm::LogEvent out_;
  std::thread thread_;
};

}  // namespace stewart::daemon
