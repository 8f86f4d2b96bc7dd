// Identification off the loop's thread ([D2]): one runCalibration at a time on
// a background thread, or inline (replay: so the result arrives at the same
// point of the input every time). The result is an event: the job hands it to
// the `post` callback when it is done, and the owner applies it on its own thread.
#pragma once

#include "daemon/calibration/calibration_job.hpp"

#include <functional>
#include <thread>
#include <vector>

namespace stewart::daemon {

/// What a finished identification gives back: the result and what it was computed from.
struct IdentificationOutcome {
  CalibrationResult result;
  std::vector<CapturedSample> samples;
  double wall_s = 0;  ///< computing time
};

class IdentificationJob {
 public:
  using Post = std::function<void(IdentificationOutcome&&)>;
  /// `fault_injector` (tests only): called on the job's thread before it runs; may throw.
  IdentificationJob(bool synchronous, std::function<void(const char* thread)> fault_injector);
  ~IdentificationJob() { join(); }
  IdentificationJob(const IdentificationJob&) = delete;
  IdentificationJob& operator=(const IdentificationJob&) = delete;

  /// Identifies from `samples` starting at `current`; `post` gets the outcome (on the job's thread,
  /// or before start() returns when synchronous). An exception becomes a result that is not accepted.
  void start(const Geometry& current, std::vector<CapturedSample> samples, const CalibrationOptions& o, Post post);
  /// Waits for a running job (its outcome is posted by then).
  void join();

 private:
  bool synchronous_;
  std::function<void(const char*)> fault_injector_;
  std::thread thread_;
};

}  // namespace stewart::daemon
