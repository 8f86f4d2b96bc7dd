// The sample journal of stewart-calibd ([D2]): every captured sample is
// appended as one JSON line and fsync'ed before the schedule moves on, so a
// restart (crash, power loss) resumes where it stopped and never loses a
// captured sample. The first line identifies the session (schedule and
// platform); a journal of another session is refused, not mixed.
//
//   {"journal": "stewart-calib samples", "version": 1, "session": "...", "platform": "...", "poses": 102}
//   {"index": 0, "validation": false, "utime": ..., "q_mm": [...], "t_mm": [...], "angles_rad": [...],
//    "covariance": [36 values], "used": 10, "rejected": 0}
//
//   {"skipped": true, "index": 3, "utime": ..., "reason": "not reached within 30 s ..."}
// A torn last line (power cut mid-write) is ignored with a warning.
#pragma once

#include "daemon/schedule/schedule_runner.hpp"

#include <deque>
#include <string>
#include <vector>

namespace stewart::daemon {

/// A pose the schedule skipped: {"skipped": true, "index": i, "utime": u, "reason": "..."}.
struct SkipRecord {
  int index = 0;
  std::int64_t utime = 0;
  std::string reason;
};

struct JournalHeader {
  std::string session;   ///< e.g. the schedule file's content hash
  std::string platform;  ///< geometry name
  int poses = 0;         ///< schedule length
};

class Journal {
 public:
  /// Opens (creating when missing) the journal at `path` for `header`.
  /// Existing samples of the same session are loaded into `loaded`.
  /// Returns an empty string, or what went wrong (another session's journal,
  /// unreadable file) — the caller refuses to start then.
  std::string open(const std::string& path, const JournalHeader& header, std::vector<CapturedSample>& loaded,
                   std::vector<std::string>& warnings, std::vector<SkipRecord>* skipped = nullptr);
  /// Appends one sample and fsyncs; "" or the error. When the write fails (a full
  /// disk: ENOSPC) the file is cut back to its last whole line — never a torn line
  /// in the middle — and the entry is kept, in order, for flush() to write later.
  std::string append(const CapturedSample& s);
  /// Appends a skipped pose (so that a resumed run does not try it again) and fsyncs; as append().
  std::string appendSkip(const SkipRecord& s);
  /// Writes the entries kept after a failed write; "" when none is left.
  std::string flush();
  /// Entries waiting to be written (0 normally).
  std::size_t pending() const { return pending_.size(); }
  void close();
  ~Journal() { close(); }

  const std::string& path() const { return path_; }

 private:
  std::string enqueue(std::string line);

  int fd_ = -1;
  std::string path_;
  std::deque<std::string> pending_;  ///< whole lines not yet on disk, oldest first
};

/// One journal line ⇄ sample (exposed for tests and replay tools).
std::string sampleToJsonLine(const CapturedSample& s);
bool sampleFromJsonLine(const std::string& line, CapturedSample& s, std::string& why);

}  // namespace stewart::daemon
