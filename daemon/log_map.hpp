// An LCM log file mapped read-only, and its events parsed in place: the channel and
// the data of an event point into the mapping (no allocation, no copy of a 6.3 MB
// stereo image).
//
// The format (LCM's log file format, all big-endian): sync word 0xEDA1DA01, int64
// event number, int64 timestamp, int32 channel length, int32 data length, channel,
// data. parseEventAt() applies the rule of LCM 1.5.3's lcm_eventlog_read_next_event
// to the bytes, so that both readers see the same events in any file (damaged ones
// included; tests/daemon/test_log_reader.cpp compares them).
//
// A file that shrinks while it is mapped: touching a page past its new end raises
// SIGBUS, which would kill the process wherever the pixels are read (the decoder,
// the detector, another thread). Each mapping makes sure a SIGBUS handler is in
// place: a fault inside a mapping replaces the mapping from the faulting page on
// with zero pages (mmap MAP_FIXED, anonymous) and marks it shrunk; the access then
// reads zeros. Any other SIGBUS goes to the handler that was there before. Only the
// size at the time of mapping (an fstat snapshot) is ever mapped; growth after that
// is the reader's business (log_reader.hpp).
#pragma once

#include <cstdint>
#include <memory>

namespace stewart::daemon {

inline constexpr std::uint32_t kLcmSyncWord = 0xEDA1DA01u;

/// One event in place.
struct MappedEvent {
  std::int64_t eventnum = 0, timestamp = 0;
  const char* channel = nullptr;
  std::int32_t channellen = 0;
  const unsigned char* data = nullptr;
  std::int32_t datalen = 0;
  long begin = 0;  ///< offset of its sync word
  long end = 0;    ///< where LCM's reader would stand after it
};

/// The first `size` bytes of a file, mapped read-only (madvise sequential).
class LogMapping {
 public:
  /// Maps the first `size` (> 0) bytes of the open file `fd`; nullptr when mmap fails.
  static std::shared_ptr<LogMapping> map(int fd, long size);
  ~LogMapping();
  LogMapping(const LogMapping&) = delete;
  LogMapping& operator=(const LogMapping&) = delete;

  const unsigned char* bytes() const { return base_; }
  long size() const { return size_; }
  /// Offset from which the pages read as zeros because the file shrank under the mapping; -1: none.
  long shrunkFrom() const;
  /// Drops the page-table entries of [from, to) (the page cache keeps the pages): the resident
  /// set of a long replay stays bounded. Reading there again faults the pages back in.
  void release(long from, long to) const;

 private:
  LogMapping(unsigned char* base, long size, int slot) : base_(base), size_(size), slot_(slot) {}
  unsigned char* base_;
  long size_;
  int slot_;  ///< its entry in the SIGBUS handler's table
};

/// Offset of the first sync word at or after `from` in `bytes[0, size)`, or -1.
long findSyncWord(const unsigned char* bytes, long size, long from);

enum class Parse {
  Event,       ///< a whole event, followed by a sync word
  EventAtEnd,  ///< a whole event followed by fewer than 4 bytes: LCM reads them and returns the event
  Bad,         ///< a bad header, or no sync word after the data: LCM returns NULL
  End,         ///< the bytes end before the next sync word or inside the event: LCM returns NULL
};

/// What LCM's reader does when it reads on from `from` (it first skips to the next sync word):
/// an event needs a whole header with 0 < channel length < 1000 and data length ≥ 0, channel and
/// data inside the bytes, and after the data a sync word or fewer than 4 bytes. `e` is filled
/// for Event and EventAtEnd.
Parse parseEventAt(const unsigned char* bytes, long size, long from, MappedEvent& e);

}  // namespace stewart::daemon
