// The bring-up watchdog ([P1], `safety.watchdog` in config/rig.yaml): while the daemon drives the
// platform (REQUEST, MOVING, SETTLING, CAPTURING), leg readings or stereo pairs that stay away longer
// than the configured time make it stop requesting poses and abort the schedule (ABORTED with the
// reason in stewart.schedule_status_t; the controller kit's abort handler hears it). Pure logic:
// the loop tells it when legs were seen (its clock: the stereo pairs' utime) and how long the
// cameras have been silent (the calibration thread's wall clock: no pair, no utime).
#pragma once

#include <cstdint>
#include <string>

namespace stewart::daemon {

struct WatchdogOptions {
  std::int64_t legs_silent_us = 1'000'000;     ///< 0: off
  std::int64_t cameras_silent_us = 2'000'000;  ///< 0: off
};

class Watchdog {
 public:
  explicit Watchdog(WatchdogOptions opt = {}) : opt_(opt) {}

  /// A stereo pair came with leg readings at `utime`.
  void legsSeen(std::int64_t utime) { last_legs_ = utime; }
  /// Legs check at the loop's clock `now`; `driving`: the platform is being driven. A watch starts
  /// when driving starts (legs seen before count from then). Returns the reason to abort, or "".
  std::string checkLegs(std::int64_t now, bool driving);
  /// Cameras check: no stereo pair for `silent_us` (wall clock) while driving. Reason or "".
  std::string checkCameras(std::int64_t silent_us, bool driving) const;
  const WatchdogOptions& options() const { return opt_; }

 private:
  WatchdogOptions opt_;
  std::int64_t last_legs_ = -1;
  std::int64_t armed_at_ = -1;  ///< when driving started; -1 while not driving
};

}  // namespace stewart::daemon
