// The calibration loop of stewart-calibd ([D2]): one capture mode
// (daemon/schedule/: the active schedule or passive capture) fed with one
// record per stereo pair, the sample journal and session files
// (daemon/calibration/), the identification job, and what the loop tells the
// world: pose requests, schedule status, kinematic parameters (latched: again
// on every status tick), as domain values to a CalibrationOutput.
//
// One thread drives it (the calibration thread live, daemon/calibration_thread;
// the reading thread in replay); its clock is the records' utime, so a replay
// of a log goes through exactly the same transitions as the live run that made
// it. The identification result is an event: the job queues it and wakes the
// loop's owner (setEventWake), which applies it on the loop's thread
// (deliverEvents); with synchronous identification (replay) it is applied with
// the record being handled. Nothing polls for it. No LCM here: the wire
// (daemon/wire.hpp) converts at the edge.
#pragma once

#include "daemon/calibration/identification_job.hpp"
#include "daemon/calibration/journal.hpp"
#include "daemon/calibration/session_lock.hpp"
#include "daemon/calibration_output.hpp"
#include "daemon/config.hpp"
#include "daemon/leg_buffer.hpp"
#include "daemon/schedule/capture_mode.hpp"
#include "daemon/schedule/watchdog.hpp"

#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace stewart::daemon {

/// What the vision made of one stereo pair, with the leg readings at its utime.
struct FrameRecord {
  std::int64_t utime = 0;
  std::int64_t seq = 0;
  bool dropped = false;      ///< never measured (the stereo queue was full)
  bool valid = false;        ///< a pose was measured
  Pose pose;                 ///< B_T_A (Eq. 16–19)
  Mat6 covariance = Mat6::Zero();
  LegLookupStatus legs_status = LegLookupStatus::Unavailable;
  LegVector q = LegVector::Zero();
  std::string reason;        ///< why not valid
};

struct CalibrationSetup {
  Channels channels;
  Geometry nominal;            ///< the platform of the configuration (δζ of the messages is relative to it)
  Geometry current;            ///< parameters the pose requests are computed with (nominal or --params);
                               ///< identification starts from them
  std::string params_source;   ///< where `current` came from (for messages)
  bool params_identified = false;  ///< `current` is an identified geometry (--params)
  Schedule schedule;
  std::string schedule_path;
  CalibrationConfig config;
  std::string session_dir;     ///< journal and results; its last component is the calibration id
  bool resume = false;         ///< continue the journal in session_dir
  std::int64_t status_period_us = 1'000'000;
  /// Identify on the loop's thread, inside the input that completed the schedule
  /// (replay: makes the DONE transition's time deterministic too).
  bool synchronous_identification = false;
  /// Test seam (unset in the product): called in the identification job before it runs; may throw.
  std::function<void(const char* thread)> fault_injector;
};

/// Counters of the loop (frames_invalid: pairs the schedule needed that had no pose).
struct LoopCounters {
  std::int64_t frames = 0, frames_dropped = 0, frames_without_legs = 0, frames_invalid = 0, commands = 0,
               foreign_pose_requests = 0;
};

/// The operator's commands: stewart.command_t's COMMAND_* codes (the wire checks that they agree).
namespace command {
inline constexpr std::int8_t kStart = 0, kAbort = 1, kReset = 2, kIdentifyNow = 3, kSkipPose = 4, kContinue = 5;
}
/// Internal command code of another daemon's pose request or driving schedule status (argument:
/// its calibration id). Never a stewart.command_t code (those are >= 0).
inline constexpr std::int8_t kForeignPoseRequestEvent = -128;

class CalibrationLoop : private ScheduleSink {
 public:
  CalibrationLoop(CalibrationSetup setup, CalibrationOutput& out);
  /// The loop's messages as LCM messages on setup.channels into `out`: through the wire, which is
  /// where this constructor is defined (daemon/wire.cpp).
  CalibrationLoop(CalibrationSetup setup, MessageOut& out);
  ~CalibrationLoop() override;
  CalibrationLoop(const CalibrationLoop&) = delete;
  CalibrationLoop& operator=(const CalibrationLoop&) = delete;

  /// Opens the session directory and the journal (loading it when resuming).
  /// Returns "" or what went wrong (the daemon refuses to start then).
  std::string open();
  /// The `--start` flag / `start: true`: starts (or resumes) at the first record.
  void requestStart() { start_pending_ = true; }

  /// One stereo pair, in seq order (FrameRecord::dropped for a pair the queue
  /// dropped). Feeds legs, then — when the capture mode wants it — the pose.
  void onFrame(const FrameRecord& r);
  /// Split form of onFrame for replay, which measures only the pairs whose pose
  /// matters: onFrameLegs returns whether the pose is wanted; then onFramePose.
  bool onFrameLegs(const FrameRecord& r);
  void onFramePose(const FrameRecord& r);

  /// Another daemon's pose request, or its schedule status in a driving state (a calibration id not ours):
  /// two daemons must not drive one platform. A running active schedule is aborted, and START is
  /// refused while such requests keep coming (for `kForeignDriverHold_us` after the last one).
  void onForeignPoseRequest(const std::string& other_id, std::int64_t now);
  static constexpr std::int64_t kForeignDriverHold_us = 10'000'000;
  /// `now` < 0: no stereo pair has given the loop a clock yet (a START then waits for the first pair).
  /// kForeignPoseRequestEvent goes to onForeignPoseRequest.
  void onCommand(std::int8_t command, const std::string& argument, const std::string& sender, std::int64_t now);
  /// Before the first pair (no clock yet): the status and the latched parameters every status period of
  /// the wall clock `wall_now`, so a controller sees them even while the cameras are silent.
  void heartbeat(std::int64_t wall_now);
  /// Timeouts, the legs watchdog and the 1 Hz status + latched parameters. `now` never goes back (older
  /// values are ignored).
  void tick(std::int64_t now);
  /// The cameras watchdog ([P1]): no stereo pair for `silent_us` of the wall clock (the calibration
  /// thread calls this while it waits; replay never does).
  void camerasSilent(std::int64_t silent_us);

  /// Called (on the job's thread) when an event waits: the owner then calls deliverEvents() on the
  /// loop's thread. Set before the first input.
  void setEventWake(std::function<void()> wake) { wake_ = std::move(wake); }
  /// Applies the events that wait (a finished identification).
  void deliverEvents();
  /// Waits for a running identification and applies its result (replay, shutdown).
  void finishIdentification();

  ScheduleState state() const { return mode_->state(); }
  bool finished() const;  ///< DONE, FAULT or ABORTED and no identification running
  const std::optional<CalibrationResult>& result() const { return result_; }
  const std::string& calibrationId() const { return calibration_id_; }
  const std::string& sessionDir() const { return setup_.session_dir; }
  const LoopCounters& counters() const { return counters_; }
  const std::vector<CapturedSample>& samples() const { return mode_->samples(); }
  /// The parameters currently held (nominal/--params, or the accepted identified ones).
  const ParameterSet& params() const { return params_; }
  std::string lastMessage() const { return last_message_; }

 private:
  CalibrationLoop(CalibrationSetup&& setup, CalibrationOutput* out, std::unique_ptr<CalibrationOutput> owned);

  // ScheduleSink: what the capture mode reports.
  void requestPose(const PoseTarget& target) override;
  void stateChanged(ScheduleState state, const PoseTarget* current, const std::string& message) override;
  void sampleCaptured(const CapturedSample& sample) override;
  void poseSkipped(const PoseTarget& target, const std::string& reason) override;
  void startIdentification(const std::vector<CapturedSample>& samples) override;

  std::string openJournal();
  void journalFailed(const std::string& err);  ///< a write failed: say so (the journal keeps the entry)
  void retryJournal();                         ///< every status period while entries wait
  void advanceClock(std::int64_t t);
  void maybeStart();
  bool startRefused();  ///< another daemon drove the platform lately: START refused, said why
  void afterRecord();
  void watchdogAbort(const std::string& why);
  void onIdentified(IdentificationOutcome&& o);
  void publishStatus(const std::string& message);
  void publishParams();
  void setParams(const Geometry& g, bool identified, const CalibrationResult* r);
  std::string reportExtra() const;

  CalibrationSetup setup_;
  std::unique_ptr<CalibrationOutput> owned_out_;  ///< the wire, when constructed over a MessageOut
  CalibrationOutput& out_;
  std::unique_ptr<CaptureMode> mode_;
  Watchdog watchdog_;
  std::string foreign_driver_;            ///< calibration id of another daemon requesting poses
  std::int64_t foreign_seen_ = -1;        ///< when (loop clock), -1 never
  std::string journal_error_;  ///< the last write error while entries wait
  SessionLock lock_;  ///< taken before the journal is opened; held while the loop lives
  Journal journal_;
  bool journal_deferred_ = false;
  std::vector<CapturedSample> loaded_;
  std::vector<SkipRecord> loaded_skips_;
  std::int64_t resume_after_ = -1;  ///< utime of the journal's last entry (resume)
  std::string calibration_id_;
  std::int64_t now_ = 0;
  bool have_clock_ = false;
  bool start_pending_ = false;
  std::int64_t next_status_ = 0;
  std::int64_t next_heartbeat_ = 0;   ///< wall clock, before the first pair only
  std::int64_t heartbeat_utime_ = 0;  ///< wall clock of the last heartbeat
  /// utime of an outgoing message: the loop's clock, or the heartbeat's before the first pair.
  std::int64_t messageUtime() const { return have_clock_ ? now_ : heartbeat_utime_; }
  std::string last_message_;
  LoopCounters counters_;
  ParameterSet params_;
  std::optional<CalibrationResult> result_;

  // Phase timing (utime of the records): schedule start → identification start; its computing time.
  std::int64_t schedule_start_ = -1, identification_start_ = -1;
  double identification_wall_s_ = 0;

  // Identification: one at a time; its outcome waits in the inbox until the loop's thread applies it.
  IdentificationJob job_;
  bool identifying_ = false;
  std::mutex inbox_mutex_;
  std::optional<IdentificationOutcome> inbox_;
  std::function<void()> wake_;
};

/// "cal-YYYYMMDDTHHMMSSZ" of a utime (µs since the epoch).
std::string calibrationIdFor(std::int64_t utime);

}  // namespace stewart::daemon
