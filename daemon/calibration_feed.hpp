// The hand-over from the vision workers (and the LCM receive thread, for
// commands; the identification job, for its wake-up) to the calibration thread
// of stewart-calibd: a bounded ring of
// events allocated at start-up, and a re-ordering stage that gives the
// calibration loop the stereo pairs in seq order whatever worker finished
// first (every seq arrives once: measured, or `dropped` by the stereo queue).
#pragma once

#include "daemon/calibration_loop.hpp"

#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

namespace stewart::daemon {

struct FeedEvent {
  /// Wake: an event of the loop waits (CalibrationLoop::deliverEvents).
  enum class Kind : std::int8_t { Frame, Command, Wake } kind = Kind::Frame;
  FrameRecord frame;
  std::int8_t command = 0;
  std::string argument, sender;
};

class CalibrationFeed {
 public:
  explicit CalibrationFeed(int capacity);

  /// Producers (any thread). When the ring is full the oldest frame event is
  /// overwritten and counted (the calibration thread is stalled: a full disk?);
  /// commands and wake-ups are never overwritten by frames.
  void pushFrame(const FrameRecord& r);
  void pushCommand(std::int8_t command, const std::string& argument, const std::string& sender);
  void pushWake();
  void stop();

  /// Consumer: waits up to `timeout_us` for an event; false on timeout or stop.
  bool pop(FeedEvent& out, std::int64_t timeout_us);
  bool stopped() const;
  std::int64_t overwritten() const;

 private:
  /// The slot the next event goes into (making room by dropping the oldest frame event), or null.
  FeedEvent* claimSlotLocked(FeedEvent::Kind kind);
  std::vector<FeedEvent> ring_;
  int head_ = 0, size_ = 0;
  std::int64_t overwritten_ = 0;
  bool stopped_ = false;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
};

/// Puts frame records back into seq order (seq 1, 2, 3, …). A record more than
/// `window` ahead of a missing one makes it count as lost.
class FrameReorder {
 public:
  explicit FrameReorder(int window = 64);
  /// Accepts one record; calls emit(record) for every record now in order.
  template <class F>
  void put(const FrameRecord& r, F&& emit) {
    if (r.seq < next_) {  // older than what was already given out
      ++late_;
      return;
    }
    Slot& s = slots_[static_cast<std::size_t>(r.seq % window_)];
    if (s.present) flushUntil(r.seq - window_ + 1, emit);
    s.record = r;
    s.present = true;
    if (r.seq - next_ >= window_) flushUntil(r.seq - window_ + 1, emit);
    drain(emit);
  }
  std::int64_t lost() const { return lost_; }
  std::int64_t late() const { return late_; }

 private:
  struct Slot {
    FrameRecord record;
    bool present = false;
  };
  template <class F>
  void drain(F& emit) {
    for (;;) {
      Slot& s = slots_[static_cast<std::size_t>(next_ % window_)];
      if (!s.present || s.record.seq != next_) return;
      s.present = false;
      ++next_;
      emit(s.record);
    }
  }
  /// Gives up on every missing seq below `seq`.
  template <class F>
  void flushUntil(std::int64_t seq, F& emit) {
    while (next_ < seq) {
      Slot& s = slots_[static_cast<std::size_t>(next_ % window_)];
      if (s.present && s.record.seq == next_) {
        s.present = false;
        emit(s.record);
      } else {
        ++lost_;
      }
      ++next_;
    }
  }
  int window_;
  std::vector<Slot> slots_;
  std::int64_t next_ = 1;
  std::int64_t lost_ = 0, late_ = 0;
};

}  // namespace stewart::daemon
