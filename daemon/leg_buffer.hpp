// Leg readings q_1…q_6 in a ring buffer allocated at start-up, kept in utime
// order and interpolated to the capture time of each stereo pair. Readings are
// never dropped for being late; only invalid ones (NaN/inf, duplicated seq)
// are refused, and the ring overwrites its oldest entry only when full (counted).
// A publisher restart (its seq counter starts again while its clock goes on) or
// a clock that jumps backwards starts a new epoch: the ring is emptied and the
// reading kept, instead of every later reading being refused as a duplicate or
// sorted behind the old ones.
#pragma once

#include "daemon/reasons.hpp"
#include "kinematics/types.hpp"

#include <cstdint>
#include <mutex>
#include <vector>

namespace stewart::daemon {

struct LegSample {
  std::int64_t utime = 0;
  std::int64_t seq = 0;
  LegVector q = LegVector::Zero();  ///< mm
  std::int8_t controller_state = 0;
};

enum class LegLookupStatus : std::int8_t { Interpolated = 0, Held = 1, Unavailable = 2 };

struct LegLookup {
  LegLookupStatus status = LegLookupStatus::Unavailable;
  LegVector q = LegVector::Zero();
};

struct LegPushResult {
  bool accepted = false;
  /// Why refused; when accepted: LegOutOfOrderSeq (late reading), LegPublisherRestart
  /// or LegClockBackwards (a new epoch began with this reading), else None.
  Reason reason = Reason::None;
  bool overwrote_oldest = false;
};

class LegBuffer {
 public:
  /// `clock_jump_us`: a reading this much older than the newest is not late but
  /// from a clock that jumped backwards (network reordering is milliseconds).
  explicit LegBuffer(int capacity, std::int64_t clock_jump_us = 1'000'000);

  LegPushResult push(const LegSample& s);
  /// Linear interpolation between the readings around `utime`; the newest one
  /// is held when `utime` is at most `hold_us` after it.
  LegLookup at(std::int64_t utime, std::int64_t hold_us) const;

  int size() const;
  int capacity() const { return capacity_; }
  /// Epochs begun after the first (publisher restarts + backward clock jumps).
  std::int64_t epochs() const;

 private:
  const LegSample& get(int i) const { return ring_[static_cast<std::size_t>((head_ + i) % capacity_)]; }
  LegSample& get(int i) { return ring_[static_cast<std::size_t>((head_ + i) % capacity_)]; }

  void startEpoch();

  int capacity_;
  std::int64_t clock_jump_us_;
  std::int64_t epochs_ = 0;
  std::vector<LegSample> ring_;
  int head_ = 0, size_ = 0;
  bool have_seq_ = false;
  std::int64_t newest_seq_ = 0;
  mutable std::mutex mutex_;
};

}  // namespace stewart::daemon
