// stewart-calibd's real-time measurement path (DESIGN.md, "The real-time path"):
//
//   LCM receive thread ── decode + validate only ──> FrameQueue (bounded, drop oldest)
//        │                                               │
//        └─ leg readings ──> LegBuffer (ring, kept)      └─> vision worker(s): MeasurementStage,
//                                   └──── interpolated to each pair's utime ──┘  publish measured pose
//                                                            └─> CalibrationThread (with a schedule)
//   status thread: 1 Hz heartbeat (counters, link states, queue depths, latency p50/p99)
//
// The LCM object is the caller's (a udpm:// instance in stewart-calibd, a
// memq:// one shared with the test in-process). Every buffer of the frame path
// is allocated in start().
#pragma once

#include "daemon/calibration_loop.hpp"
#include "daemon/calibration_thread.hpp"
#include "daemon/clock.hpp"
#include "daemon/config.hpp"
#include "daemon/frame_assembler.hpp"
#include "daemon/frame_queue.hpp"
#include "daemon/image_decode.hpp"
#include "daemon/latency.hpp"
#include "daemon/leg_buffer.hpp"
#include "daemon/measurement_stage.hpp"
#include "daemon/reasons.hpp"
#include "daemon/wire.hpp"

#include <bot_core/image_t.hpp>
#include <bot_core/images_t.hpp>
#include <lcm/lcm-cpp.hpp>
#include <stewart/daemon_status_t.hpp>
#include <stewart/leg_readings_t.hpp>
#include <stewart/measured_pose_t.hpp>
#include <stewart/pose_request_t.hpp>
#include <stewart/schedule_status_t.hpp>

#include <atomic>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace stewart::daemon {

/// What a daemon process does: the calibration daemon (images or detections in, poses, schedule and
/// parameters out), or the detect role of a camera host (images in, stewart.stereo_detections_t out,
/// its heartbeat on channels.detect_status; no legs, no poses, no schedule).
enum class Role { Calibrate, Detect };

/// Latency stages of the status message, in this order.
enum class Stage : int { Decode = 0, Queue, Measure, Publish, Total, kCount };
const char* stageName(Stage s);

/// Counters of the status message (besides the per-reason ones).
struct Counters {
  std::atomic<std::int64_t> image_messages_in{0}, decode_errors{0}, frames_in{0}, frames_measured{0},
      frames_invalid{0}, leg_messages_in{0}, leg_messages_rejected{0};
  ReasonCounters reasons;
};

class Daemon {
 public:
  /// `legs_lcm`: the LCM of the leg readings when they come on their own URL
  /// (DaemonConfig::legs_lcm_url); null: on `lcm` with everything else.
  /// `calibration`: the [D2] calibration loop (schedule, identification), driven
  /// by its own CalibrationThread; null: measurement only.
  Daemon(const DaemonConfig& cfg, lcm::LCM& lcm, StageFactory factory, lcm::LCM* legs_lcm = nullptr,
         CalibrationLoop* calibration = nullptr, Role role = Role::Calibrate);
  ~Daemon();
  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;

  /// The detect role's output ([D4], `--out-lcm-url`): the detections and the detect status are published on
  /// `out` (e.g. ttl=1 to the calibration host) while the images come on the input LCM (ttl=0, the camera
  /// host only). Before start().
  void setOutput(lcm::LCM* out) { out_ = out; }
  /// Subscribes, allocates the frame path and starts the workers and the status thread.
  void start();
  /// Runs the LCM receive loop on the calling thread until `stop` becomes true
  /// (checked every 50 ms). Returns false when LCM reported an error.
  bool receiveLoop(const std::atomic<bool>& stop);
  /// Stops the workers and the status thread (after receiveLoop returned);
  /// publishes a last status with STATE_STOPPING. Idempotent.
  void shutdown();

  /// The heartbeat as it would be published now (also used by tests).
  stewart::daemon_status_t makeStatus();
  const Counters& counters() const { return counters_; }
  /// Start-up remarks (receive-buffer check, missing optional files).
  const std::vector<std::string>& startupMessages() const { return startup_messages_; }
  /// Why the daemon stopped on its own (a thread failed: receiveLoop returned false), or "".
  std::string fault() const;

  /// Test seam (unset in the product): called at the top of every iteration of the
  /// worker, calibration and status threads with the thread's name; it may throw or
  /// stall, to prove that each entry point reports and recovers or stops cleanly.
  using FaultInjector = std::function<void(const char* thread)>;
  void setFaultInjector(FaultInjector f) { fault_injector_ = std::move(f); }

 private:
  void onStereo(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void onLeft(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void onRight(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void onHalf(int camera, const lcm::ReceiveBuffer* rbuf);
  void onDetections(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void onLegs(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void onCommand(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void onPoseRequest(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void onScheduleStatus(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void enqueue(StereoFrame* f, std::int64_t utime, std::int64_t received_us);
  /// The assembled frame `f` into the queue, or back to the pool with the refusal `r` counted (its detail
  /// prefixed with `channel` when given).
  void admit(StereoFrame* f, Reason r, const char* channel, std::int64_t utime, std::int64_t received_us);
  void count(Reason r, const std::string& detail);
  /// Runs a thread's body; an exception stops the daemon with the reason (never std::terminate).
  template <class F>
  void guarded(const char* thread, F&& body);
  void fail(const std::string& why);
  void inject(const char* thread) {
    if (fault_injector_) fault_injector_(thread);
  }
  struct Worker;  ///< a vision worker's stage and reused buffers
  void workerLoop(int index);
  void measure(Worker& w, const StereoFrame& f, int index);
  void countMeasurement(const Measurement& m, const LegLookup& legs, std::int64_t seq);
  void publishDetections(Worker& w, std::int64_t utime, std::int64_t seq, const std::array<std::int64_t, 2>& exposure);
  /// What this process reads: the images (detect role: their layout) or detections.
  InputMode input() const { return role_ == Role::Detect ? cfg_.image_layout : cfg_.input_mode; }
  std::string inputChannels() const;
  void countDetected(Worker& w, std::int64_t utime, std::int64_t seq, const std::array<std::int64_t, 2>& exposure,
                     std::int64_t received, std::int64_t t_measured);
  void statusLoop();

  DaemonConfig cfg_;
  lcm::LCM& lcm_;
  lcm::LCM* legs_lcm_ = nullptr;
  StageFactory factory_;
  Role role_ = Role::Calibrate;
  lcm::LCM* out_ = nullptr;  ///< setOutput(): the detections and the status go there
  lcm::LCM& statusLcm() { return out_ ? *out_ : lcm_; }
  DetectorSettings detector_;  ///< the digest our detections carry
  std::array<std::string, 2> sources_;  ///< camera identities in our detections (cameraSources)
  std::unique_ptr<FrameQueue> queue_;
  std::unique_ptr<LegBuffer> legs_;
  Counters counters_;
  std::array<LatencyHistogram, static_cast<std::size_t>(Stage::kCount)> latency_;
  std::vector<std::string> startup_messages_;

  // Receive thread only (no locking).
  std::unique_ptr<FrameAssembler> assembler_;
  stewart::pose_request_t pose_request_msg_;
  stewart::schedule_status_t schedule_status_msg_;

  std::atomic<std::int64_t> last_image_us_{-1}, last_legs_us_{-1};
  std::int64_t started_us_ = 0;
  std::vector<std::thread> workers_;
  std::thread status_thread_;
  CalibrationLoop* loop_ = nullptr;
  std::unique_ptr<CalibrationThread> calibration_;
  std::mutex status_mutex_;
  std::condition_variable status_cv_;
  bool stopping_ = false;
  bool started_ = false, shut_down_ = false;
  std::int8_t last_state_ = -1, last_cameras_ = -1, last_legs_ = -1;
  FaultInjector fault_injector_;
  std::atomic<bool> faulted_{false};
  mutable std::mutex fault_mutex_;
  std::string fault_;
};

}  // namespace stewart::daemon
