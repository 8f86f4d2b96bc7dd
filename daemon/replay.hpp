// Batch reprocessing of logged LCM files ([D2]): `stewart-calibd --replay LOG…
// --out DIR`. Each log is read (daemon/log_reader: mapped, in LCM's format) and run through the
// same pipeline as live — image decoding, the measurement stage, leg readings
// interpolated to each pair's utime, the calibration loop — as fast as it can,
// with the messages' utime as the clock. The result is deterministic.
//
// Speed without changing the result: a pair's pose only matters while the
// schedule is SETTLING or CAPTURING (ScheduleRunner::wantsPoses), so replay
// measures just those pairs (every pair while the stage is stateful, or when
// --out-log asks for the measured poses).
#pragma once

#include "daemon/calibration_loop.hpp"
#include "daemon/config.hpp"
#include "daemon/measurement_stage.hpp"

#include <optional>
#include <string>
#include <vector>

namespace stewart::daemon {

struct ReplayOptions {
  std::vector<std::string> logs;
  std::string out_dir;                  ///< one log: the session directory; several: DIR/<log name>/
  std::optional<std::string> out_log;   ///< write the loop's messages (and measured poses) into this LCM log
  bool progress = true;                 ///< percent, events/s, ETA on stderr
  bool resume = false;                  ///< continue the journals found in the session directories
  bool measure_all = false;             ///< measure every pair (benchmarks: the cost of full reprocessing)
};

struct ReplayLogResult {
  std::string log, session_dir;
  bool ok = false;
  std::string message;                  ///< the summary line's reason
  std::int64_t events = 0, pairs = 0, measured = 0, legs = 0, bad_messages = 0;
  double wall_s = 0, log_s = 0;         ///< processing time; span of the log's utimes
  bool damaged = false;                 ///< stopped before the end of the file
  std::optional<CalibrationResult> result;
  std::string final_state;
};

/// Replays every log; returns one result per log (also printed as a summary line).
std::vector<ReplayLogResult> runReplay(const DaemonConfig& cfg, const CalibrationSetup& setup, const StageFactory& factory,
                                       const ReplayOptions& opt);

}  // namespace stewart::daemon
