// What a log reader skipped, and the one resynchronisation rule both of the replay's
// readers (the mapped one and LCM's) follow: after a bad event header, go on at the
// next sync word (0xEDA1DA01) after the last whole event, counting the bytes skipped
// and the event numbers that never came.
#pragma once

#include <cstdint>

namespace stewart::daemon {

struct LogDamage {
  long good_end = 0;              ///< file offset after the last whole event
  long first_gap_at = -1;         ///< offset of the first damage (-1: none)
  std::int64_t skipped_bytes = 0; ///< bytes skipped to resynchronise
  int resyncs = 0;                ///< places where it resynchronised
  std::int64_t lost_events = 0;   ///< event numbers that never came
  long shrank_to = -1;            ///< the file shrank to this size while it was mapped (-1: it did not)
};

/// The reader's bookkeeping: LogDamage plus the last event number seen.
struct LogDamageState {
  LogDamage damage;
  std::int64_t last_eventnum = -1;
  static constexpr int kMaxResyncs = 1000;

  /// A whole event `eventnum` ending at `end`. A jump in the event numbers is events lost.
  void onEvent(std::int64_t eventnum, long end) {
    if (last_eventnum >= 0 && eventnum > last_eventnum + 1) {
      damage.lost_events += eventnum - last_eventnum - 1;
      if (damage.first_gap_at < 0) damage.first_gap_at = damage.good_end;
    }
    last_eventnum = eventnum;
    damage.good_end = end;
  }
  /// No event at the read position of a file of `size` bytes: where to search for the next sync
  /// word (good_end + 1), or -1 to stop (end of the file, or too many resyncs).
  long resyncSearchFrom(long size) const {
    if (size <= 0 || damage.good_end >= size || damage.resyncs >= kMaxResyncs) return -1;
    return damage.good_end + 1;
  }
  /// The sync word found at `next`: reading goes on there.
  void onResync(long next) {
    if (damage.first_gap_at < 0) damage.first_gap_at = damage.good_end;
    damage.skipped_bytes += next - damage.good_end;
    ++damage.resyncs;
    damage.good_end = next;
  }
};

}  // namespace stewart::daemon
