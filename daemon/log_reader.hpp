// The LCM log reader of `stewart-calibd --replay`.
//
// Why the project reads LCM's log format itself: LCM's reader
// (lcm_eventlog_read_next_event) allocates every event and reads it into that
// allocation — for a stereo pair of 2048×1536 GRAY images one calloc and one fread
// of 6.3 MB. Measured on this 2-core machine (bench_log_reader, the 316-pair log of
// bench/replay_tracking.py, 1.99 GB, load 3.7): LCM's reader 0.39 s for the log,
// 1.2 ms per pair (5.1 GB/s; session 5 measured 4.5 ms per pair at 1.4 GB/s), the
// mapped reader 0.003 s (0.03 s touching one byte of every page). In the replay
// (perf, tracking K = 30) LCM's reader thread was 35 % of the process's CPU, most
// of it the kernel's copy out of the page cache, on a machine whose two cores the
// two cameras' detections already share; a pair's budget at 400 pairs/s is 2.5 ms.
// A mapped file costs nothing per event but the header parse: the images are read
// where they lie in the page cache, and with tracking most of their pages are never
// touched at all. The format is small and fixed (log_map.hpp), and the mapped reader
// follows LCM 1.5.3's reading rule to the byte, so both readers see the same events
// in every file (tests/daemon/test_log_reader.cpp).
//
// LCM's reader stays where it is the right tool (log_stream.hpp): a file that is
// not a regular file or cannot be mapped, an empty file, and whatever is written
// to the file after it was mapped — a log still being written is read from the
// mapping up to the size it had when opened (an fstat snapshot; the mapping never
// goes beyond it) and from there on by LCM's reader, from the last whole event.
// A file that shrinks while mapped reads as zeros past its new end (no SIGBUS,
// log_map.hpp): the events there are not found, and damage() says it shrank.
//
// Damage, both readers alike: after a bad event header the reader goes on at the
// next sync word after the last whole event, counting the bytes it skipped and the
// event numbers that never came (log_damage.hpp).
#pragma once

#include "daemon/log_damage.hpp"
#include "daemon/log_map.hpp"
#include "daemon/log_stream.hpp"

#include <lcm/lcm-cpp.hpp>

#include <memory>
#include <string>

namespace stewart::daemon {

class LogReader {
 public:
  enum class Source {
    Auto,  ///< mapped where it can, LCM's reader for the rest
    Lcm,   ///< LCM's reader only
  };
  /// Opens `path` (check good()). `depth`: events LCM's reader reads ahead on its thread.
  explicit LogReader(const std::string& path, std::size_t depth = 4, Source source = Source::Auto);
  ~LogReader();
  LogReader(const LogReader&) = delete;
  LogReader& operator=(const LogReader&) = delete;

  bool good() const { return map_ != nullptr || (stream_ && stream_->good()); }
  /// The events come from the mapping (LCM's reader may take over for what was written since).
  bool mapped() const { return map_ != nullptr; }
  /// The next event, valid until the next call; nullptr at the end of the file.
  const lcm::LogEvent* next();
  /// Keeps the data of the event next() returned alive beyond the next call (as long as the
  /// returned handle lives).
  std::shared_ptr<const void> take();
  /// Bytes of the file read so far (progress).
  long position() const;
  /// What the reader skipped; complete once next() returned nullptr.
  LogDamage damage() const;

 private:
  const lcm::LogEvent* nextMapped();
  bool grewSinceMapped() const;
  const lcm::LogEvent* handOver(bool resync_first);
  void checkShrunk();

  std::size_t depth_;
  int fd_ = -1;
  std::shared_ptr<LogMapping> map_;
  bool map_done_ = false;
  long pos_ = 0;          ///< where LCM's reader would stand in the mapping
  long released_to_ = 0;  ///< pages before this offset were released
  LogDamageState state_;
  lcm::LogEvent out_;
  std::unique_ptr<LcmStreamReader> stream_;
};

}  // namespace stewart::daemon
