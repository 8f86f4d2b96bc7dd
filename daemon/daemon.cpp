#include "daemon/daemon.hpp"

#include "daemon/net_check.hpp"
#include "daemon/message_decode.hpp"
#include "daemon/thread_guard.hpp"

#include <spdlog/spdlog.h>
#include <stewart/command_t.hpp>
#include <stewart/measured_pose_t.hpp>
#include <stewart/stereo_detections_t.hpp>

#include <chrono>
#include <poll.h>
#include <pthread.h>
#include <sched.h>
#include <cerrno>
#include <cstring>

namespace stewart::daemon {

const char* stageName(Stage s) {
  switch (s) {
    case Stage::Decode: return "decode";
    case Stage::Queue: return "queue";
    case Stage::Measure: return "measure";
    case Stage::Publish: return "publish";
    case Stage::Total: return "total";
    case Stage::kCount: break;
  }
  return "?";
}

namespace {

bool isPowerOfTwo(std::int64_t n) { return n > 0 && (n & (n - 1)) == 0; }

int highestBit(std::int64_t n) {
  int b = -1;
  for (; n > 0; n >>= 1) ++b;
  return b;
}

/// The detector's withheld detections and the tracker's losses of one pair into the reasons (logged,
/// rate-limited, when a count passes a power of two).
void countDetections(ReasonCounters& reasons, const DetectionCounts& d) {
  const std::pair<Reason, int> counted[] = {{Reason::TargetsGeometry, d.geometry},
                                            {Reason::TargetsOverlap, d.overlap},
                                            {Reason::TargetsDuplicateId, d.duplicate_id},
                                            {Reason::TargetsTrackLost, d.track_lost}};
  for (const auto& [r, n] : counted) {
    if (n <= 0) continue;
    const std::int64_t after = reasons.add(r, n);
    if (highestBit(after - n) != highestBit(after))
      spdlog::warn("{} (#{}): {} on the last pair", reasonName(r), after, n);
  }
}

/// SCHED_FIFO for the calling thread; a warning saying what to do when refused.
void setRealtime(int priority, const char* what) {
  if (priority <= 0) return;
  sched_param p{};
  p.sched_priority = priority;
  const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p);
  if (rc != 0)
    spdlog::warn("{}: SCHED_FIFO priority {} refused ({}): run as root, give the binary CAP_SYS_NICE "
                 "(setcap cap_sys_nice+ep) or raise the rtprio limit; continuing with normal scheduling",
                 what, priority, std::strerror(rc));
  else
    spdlog::info("{}: SCHED_FIFO priority {}", what, priority);
}

}  // namespace

Daemon::Daemon(const DaemonConfig& cfg, lcm::LCM& lcm, StageFactory factory, lcm::LCM* legs_lcm,
               CalibrationLoop* calibration, Role role)
    : cfg_(cfg), lcm_(lcm), legs_lcm_(legs_lcm), factory_(std::move(factory)), role_(role), loop_(calibration) {}

std::string Daemon::inputChannels() const {
  switch (input()) {
    case InputMode::ImagesT: return cfg_.channels.stereo;
    case InputMode::ImagePair: return cfg_.channels.left + "/" + cfg_.channels.right;
    case InputMode::Detections: return cfg_.channels.detections;
  }
  return "?";
}

Daemon::~Daemon() { shutdown(); }

void Daemon::count(Reason r, const std::string& detail) {
  const std::int64_t n = counters_.reasons.add(r);
  // Rate-limited: the 1st, 2nd, 4th, 8th … occurrence of each reason.
  if (isPowerOfTwo(n)) spdlog::warn("{} (#{}): {}", reasonName(r), n, detail);
}

template <class F>
void Daemon::guarded(const char* thread, F&& body) {
  runGuarded(thread, std::forward<F>(body), [this](const std::string& why) { fail(why); });
}

void Daemon::fail(const std::string& why) {
  {
    std::lock_guard<std::mutex> lock(fault_mutex_);
    if (!fault_.empty()) return;
    fault_ = why;
  }
  faulted_.store(true);
  spdlog::critical("{} — stopping (every captured sample is in the journal: --resume continues)", why);
}

std::string Daemon::fault() const {
  std::lock_guard<std::mutex> lock(fault_mutex_);
  return fault_;
}

void Daemon::start() {
  if (started_) return;
  started_ = true;
  started_us_ = steadyMicros();
  for (const std::string& n : cfg_.notes) startup_messages_.push_back(n);
  const bool images = input() != InputMode::Detections;
  if (images) {  // a detections message is small (kilobytes): no receive-buffer question
    const std::int64_t largest =
        static_cast<std::int64_t>(stereoMessageBytes(cfg_.width, cfg_.height, cfg_.max_bytes_per_pixel)) /
        (input() == InputMode::ImagePair ? 2 : 1);
    const BufferCheck bc = checkReceiveBuffer(cfg_.lcm_url, largest, readProcInt("/proc/sys/net/core/rmem_max"),
                                              readProcInt("/proc/sys/net/core/rmem_default"));
    if (bc.applicable)
      spdlog::info("receive buffer: {} bytes effective for {}-byte image messages ({})", bc.effective_bytes, largest,
                   bc.ok ? "enough" : "TOO SMALL");
    for (const std::string& m : bc.messages) startup_messages_.push_back(m);
  }
  for (const std::string& m : startup_messages_) spdlog::warn("{}", m);
  if (role_ == Role::Detect || cfg_.publish_detections || !images) {
    detector_ = detectorSettings(cfg_);
    sources_ = cameraSources(cfg_);
    spdlog::info("detector settings {}: {}", detector_.digest, detector_.text);
  }

  queue_ = std::make_unique<FrameQueue>(cfg_.stereo_queue_capacity, cfg_.workers, images ? cfg_.width : 0,
                                        images ? cfg_.height : 0, kMaxTargets);
  legs_ = std::make_unique<LegBuffer>(cfg_.leg_buffer_capacity);
  assembler_ = std::make_unique<FrameAssembler>(cfg_);  // receive thread only (both LCMs are served there)

  // subscribeFunction with plain functions, not LCM's member-function template: GCC 12's UBSan
  // mis-instruments that template's pointer-to-member call (a false vptr report; README, sanitizers).
  auto sub = [&](lcm::Subscription* s) {
    if (s) s->setQueueCapacity(cfg_.lcm_queue_capacity);
  };
  if (input() == InputMode::ImagesT) {
    sub(lcm_.subscribeFunction(cfg_.channels.stereo, +[](const lcm::ReceiveBuffer* b, const std::string& c, Daemon* d) { d->onStereo(b, c); }, this));
  } else if (input() == InputMode::Detections) {
    sub(lcm_.subscribeFunction(cfg_.channels.detections, +[](const lcm::ReceiveBuffer* b, const std::string& c, Daemon* d) { d->onDetections(b, c); }, this));
  } else {
    sub(lcm_.subscribeFunction(cfg_.channels.left, +[](const lcm::ReceiveBuffer* b, const std::string& c, Daemon* d) { d->onLeft(b, c); }, this));
    sub(lcm_.subscribeFunction(cfg_.channels.right, +[](const lcm::ReceiveBuffer* b, const std::string& c, Daemon* d) { d->onRight(b, c); }, this));
  }
  if (role_ == Role::Calibrate) {
    auto* legs_sub = (legs_lcm_ ? *legs_lcm_ : lcm_).subscribeFunction(
        cfg_.channels.legs, +[](const lcm::ReceiveBuffer* b, const std::string& c, Daemon* d) { d->onLegs(b, c); }, this);
    if (legs_sub) legs_sub->setQueueCapacity(1000);  // leg readings are never dropped by us; give LCM room too
  }

  if (loop_) {
    calibration_ = std::make_unique<CalibrationThread>(*loop_, cfg_.calibration_feed_capacity, counters_.reasons);
    lcm_.subscribeFunction(cfg_.channels.command, +[](const lcm::ReceiveBuffer* b, const std::string& c, Daemon* d) { d->onCommand(b, c); }, this);
    lcm_.subscribeFunction(cfg_.channels.pose_request, +[](const lcm::ReceiveBuffer* b, const std::string& c, Daemon* d) { d->onPoseRequest(b, c); }, this);
    lcm_.subscribeFunction(cfg_.channels.schedule_status, +[](const lcm::ReceiveBuffer* b, const std::string& c, Daemon* d) { d->onScheduleStatus(b, c); }, this);
    calibration_->start({[this](const char* t) { inject(t); }, [this](const std::string& why) { fail(why); }});
  }
  for (int i = 0; i < cfg_.workers; ++i)
    workers_.emplace_back([this, i] { guarded("vision worker", [this, i] { workerLoop(i); }); });
  status_thread_ = std::thread([this] { guarded("status", [this] { statusLoop(); }); });
  if (legs_lcm_) spdlog::info("leg readings on their own LCM URL {}", cfg_.legs_lcm_url.value_or("(given)"));
  const char* what = input() == InputMode::ImagesT     ? "bot_core.images_t"
                     : input() == InputMode::ImagePair ? "two bot_core.image_t"
                                                       : "stewart.stereo_detections_t";
  if (role_ == Role::Detect)
    spdlog::info("detect role: listening: {} on {}; publishing stewart.stereo_detections_t on {} and the status on {} "
                 "({} worker(s), queue {})", what, inputChannels(), cfg_.channels.detections, cfg_.channels.detect_status,
                 cfg_.workers, cfg_.stereo_queue_capacity);
  else
    spdlog::info("listening: {} on {}, legs on {}; publishing {} and {} ({} worker(s), queue {})", what,
                 inputChannels(), cfg_.channels.legs, cfg_.channels.pose, cfg_.channels.status, cfg_.workers,
                 cfg_.stereo_queue_capacity);
}

bool Daemon::receiveLoop(const std::atomic<bool>& stop) {
  setRealtime(cfg_.receive_priority, "receive thread");
  int failures = 0;
  while (!stop.load()) {
    if (faulted_.load()) return false;  // a thread failed: main() shuts down and says why
    int rc = 0;
    if (legs_lcm_ == nullptr) {
      rc = lcm_.handleTimeout(50);
    } else {  // two LCMs: wait on both sockets, serve whichever is ready
      pollfd fds[2] = {{lcm_.getFileno(), POLLIN, 0}, {legs_lcm_->getFileno(), POLLIN, 0}};
      rc = poll(fds, 2, 50);
      if (rc > 0 && (fds[1].revents & POLLIN)) rc = legs_lcm_->handle();
      if (rc >= 0 && (fds[0].revents & POLLIN)) rc = lcm_.handle();
    }
    if (rc >= 0) {
      failures = 0;
      continue;
    }
    // A signal interrupts select() (EINTR): not a failure when it asked us to stop.
    if (errno == EINTR || stop.load()) continue;
    if (++failures >= 20) {
      spdlog::error("LCM receive failed 20 times in a row ({}); stopping", std::strerror(errno));
      return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

void Daemon::shutdown() {
  if (!started_ || shut_down_) return;
  shut_down_ = true;
  queue_->stop();
  {
    std::lock_guard<std::mutex> lock(status_mutex_);
    stopping_ = true;
  }
  status_cv_.notify_all();
  for (auto& t : workers_) t.join();
  if (status_thread_.joinable()) status_thread_.join();
  if (calibration_) calibration_->stop();  // drains what is queued, then stops
  stewart::daemon_status_t st = makeStatus();
  st.state = stewart::daemon_status_t::STATE_STOPPING;
  st.message = faulted_.load() ? "stopping after a fault: " + fault() : "stopping";
  statusLcm().publish(role_ == Role::Detect ? cfg_.channels.detect_status : cfg_.channels.status, &st);
}

void Daemon::enqueue(StereoFrame* f, std::int64_t utime, std::int64_t received_us) {
  f->utime = utime;
  f->seq = counters_.frames_in.fetch_add(1) + 1;
  f->received_us = received_us;
  f->queued_us = steadyMicros();
  latency_[static_cast<std::size_t>(Stage::Decode)].add(f->queued_us - received_us);
  last_image_us_.store(f->queued_us);
  std::int64_t dropped_seq = 0;
  if (queue_->push(f, &dropped_seq)) {
    count(Reason::FrameDroppedQueueFull, "stereo queue full: the vision is slower than the cameras");
    if (calibration_) {
      FrameRecord r;
      r.seq = dropped_seq;
      r.utime = utime;
      r.dropped = true;
      calibration_->feed().pushFrame(r);
    }
  }
}

void Daemon::onStereo(const lcm::ReceiveBuffer* rbuf, const std::string&) {
  const std::int64_t t0 = steadyMicros();
  counters_.image_messages_in.fetch_add(1);
  StereoFrame* f = queue_->acquire();
  std::int64_t utime = 0;
  const Reason r = assembler_->images(rbuf->data, rbuf->data_size, f->left, f->right, utime);
  admit(f, r, cfg_.channels.stereo.c_str(), utime, t0);
}

void Daemon::onDetections(const lcm::ReceiveBuffer* rbuf, const std::string&) {
  const std::int64_t t0 = steadyMicros();
  counters_.image_messages_in.fetch_add(1);
  StereoFrame* f = queue_->acquire();
  std::int64_t utime = 0;
  const Reason r = assembler_->detections(rbuf->data, rbuf->data_size, f->detections, f->counts, utime);
  admit(f, r, nullptr, utime, t0);
}

void Daemon::admit(StereoFrame* f, Reason r, const char* channel, std::int64_t utime, std::int64_t received_us) {
  if (r != Reason::None) {
    queue_->release(f);
    counters_.decode_errors.fetch_add(1);
    count(r, channel ? std::string(channel) + ": " + assembler_->detail() : assembler_->detail());
    return;
  }
  f->exposure_utime = assembler_->exposureUtimes();
  enqueue(f, utime, received_us);
}

void Daemon::onLeft(const lcm::ReceiveBuffer* rbuf, const std::string&) { onHalf(0, rbuf); }
void Daemon::onRight(const lcm::ReceiveBuffer* rbuf, const std::string&) { onHalf(1, rbuf); }

void Daemon::onHalf(int cam, const lcm::ReceiveBuffer* rbuf) {
  const std::int64_t t0 = steadyMicros();
  counters_.image_messages_in.fetch_add(1);
  const HalfResult h = assembler_->half(cam, rbuf->data, rbuf->data_size, t0);
  for (int i = 0; i < h.unpaired; ++i) count(Reason::ImageUnpaired, h.unpaired_detail);
  if (h.refused != Reason::None) {
    counters_.decode_errors.fetch_add(1);
    count(h.refused, assembler_->detail());
    return;
  }
  if (!h.complete) return;
  StereoFrame* f = queue_->acquire();
  std::int64_t utime = 0, received = 0;
  assembler_->takePair(f->left, f->right, utime, received);
  f->exposure_utime = assembler_->exposureUtimes();
  enqueue(f, utime, received);
}

void Daemon::onLegs(const lcm::ReceiveBuffer* rbuf, const std::string&) {
  counters_.leg_messages_in.fetch_add(1);
  last_legs_us_.store(steadyMicros());
  LegSample s;
  const Reason r = assembler_->legs(rbuf->data, rbuf->data_size, s);
  if (r != Reason::None) {
    counters_.leg_messages_rejected.fetch_add(1);
    count(r, assembler_->detail());
    return;
  }
  const LegPushResult p = legs_->push(s);
  if (!p.accepted) counters_.leg_messages_rejected.fetch_add(1);
  if (p.reason != Reason::None)
    count(p.reason, cfg_.channels.legs + ": seq " + std::to_string(s.seq) + " at utime " + std::to_string(s.utime) +
                        (p.accepted ? " (kept)" : " (refused)"));
  if (p.overwrote_oldest) counters_.reasons.add(Reason::LegOverwritten);
}

void Daemon::onCommand(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  stewart::command_t cmd;
  if (decodeInto(cmd, rbuf->data, rbuf->data_size, Reason::CommandInvalid, Reason::CommandInvalid) != Reason::None ||
      cmd.command < 0) {
    count(Reason::CommandInvalid, channel + ": message of " + std::to_string(rbuf->data_size) +
                                      " bytes is not a valid stewart.command_t");
    return;
  }
  if (calibration_) calibration_->feed().pushCommand(cmd.command, cmd.argument, cmd.sender);
}

// Another daemon's schedule status (at 1 Hz) in a driving state: the same as its pose requests, and
// seen within a second even between two requests.
void Daemon::onScheduleStatus(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  if (decodeInto(schedule_status_msg_, rbuf->data, rbuf->data_size, Reason::ForeignPoseRequestInvalid,
                 Reason::ForeignPoseRequestInvalid) != Reason::None) {
    count(Reason::ForeignPoseRequestInvalid, channel + ": message of " + std::to_string(rbuf->data_size) +
                                                 " bytes is not a valid stewart.schedule_status_t");
    return;
  }
  if (!drivesPlatform(schedule_status_msg_) || schedule_status_msg_.calibration_id == calibration_->calibrationId())
    return;
  count(Reason::ForeignPoseRequest, channel + ": session " + schedule_status_msg_.calibration_id + " is " +
                                        schedule_status_msg_.state_name + " (ours is " + calibration_->calibrationId() + ")");
  calibration_->feed().pushCommand(kForeignPoseRequestEvent, schedule_status_msg_.calibration_id, "");
}

// Pose requests on our channel: ours come back (multicast loops back; memq too); one with another
// calibration id is a second daemon driving the same platform.
void Daemon::onPoseRequest(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  if (decodeInto(pose_request_msg_, rbuf->data, rbuf->data_size, Reason::ForeignPoseRequestInvalid,
                 Reason::ForeignPoseRequestInvalid) != Reason::None) {
    count(Reason::ForeignPoseRequestInvalid, channel + ": message of " + std::to_string(rbuf->data_size) +
                                                 " bytes is not a valid stewart.pose_request_t");
    return;
  }
  if (pose_request_msg_.calibration_id == calibration_->calibrationId()) return;
  count(Reason::ForeignPoseRequest, channel + ": pose request of session " + pose_request_msg_.calibration_id +
                                        " (ours is " + calibration_->calibrationId() + ")");
  calibration_->feed().pushCommand(kForeignPoseRequestEvent, pose_request_msg_.calibration_id, "");
}

/// A vision worker's stage and its buffers, allocated once.
struct Daemon::Worker {
  std::unique_ptr<MeasurementStage> stage;
  Measurement m;
  stewart::measured_pose_t pose;
  stewart::stereo_detections_t det;
  std::vector<std::uint8_t> buf = std::vector<std::uint8_t>(16384);
  FrameRecord record;

  explicit Worker(std::unique_ptr<MeasurementStage> s) : stage(std::move(s)) {
    m.reason.reserve(256);
    for (auto& d : m.detections) d.reserve(kMaxTargets);
    pose.reason.reserve(256);
    pose.target_ids.reserve(kMaxTargets);
    pose.stage = stage->name();
    record.reason.reserve(256);
  }
  /// Encodes `msg` into the reused buffer and publishes it.
  template <class Msg>
  void publish(lcm::LCM& lcm, const std::string& channel, const Msg& msg) {
    const int len = msg.getEncodedSize();
    if (static_cast<std::size_t>(len) > buf.size()) buf.resize(static_cast<std::size_t>(len));
    msg.encode(buf.data(), 0, len);
    lcm.publish(channel, buf.data(), static_cast<unsigned>(len));
  }
};

void Daemon::workerLoop(int index) {
  setRealtime(cfg_.worker_priority, "vision worker");
  Worker w(factory_());
  spdlog::debug("worker {} running stage '{}'", index, w.stage->name());

  while (StereoFrame* f = queue_->pop()) {
    const std::int64_t t_pop = steadyMicros();
    latency_[static_cast<std::size_t>(Stage::Queue)].add(t_pop - f->queued_us);
    measure(w, *f, index);
    const std::int64_t t_measured = steadyMicros();
    latency_[static_cast<std::size_t>(Stage::Measure)].add(t_measured - t_pop);
    const std::int64_t utime = f->utime, seq = f->seq, received = f->received_us;
    const std::array<std::int64_t, 2> exposure = f->exposure_utime;
    queue_->release(f);  // the images are no longer needed
    if (role_ == Role::Detect) {
      countDetected(w, utime, seq, exposure, received, t_measured);
      continue;
    }
    const LegLookup legs = legs_->at(utime, cfg_.leg_hold_us);

    fillMeasuredPose(w.m, legs, utime, seq, w.pose);
    countMeasurement(w.m, legs, seq);
    if (calibration_) {
      fillFrameRecord(w.m, legs, utime, seq, w.record);
      calibration_->feed().pushFrame(w.record);
    }
    if (cfg_.publish_detections && cfg_.input_mode != InputMode::Detections) publishDetections(w, utime, seq, exposure);
    const std::int64_t t_pub0 = steadyMicros();
    w.pose.latency_us = t_pub0 - received;
    w.publish(lcm_, cfg_.channels.pose, w.pose);
    const std::int64_t t_done = steadyMicros();
    latency_[static_cast<std::size_t>(Stage::Publish)].add(t_done - t_measured);
    latency_[static_cast<std::size_t>(Stage::Total)].add(t_done - received);
  }
}

void Daemon::measure(Worker& w, const StereoFrame& f, int index) {
  try {
    inject("vision worker");
    if (cfg_.input_mode == InputMode::Detections && role_ == Role::Calibrate)
      w.stage->measure(StereoInput{nullptr, nullptr, f.utime, &f.detections, &f.counts}, w.m);
    else
      w.stage->measure(StereoInput{&f.left, &f.right, f.utime, nullptr, nullptr, role_ == Role::Detect}, w.m);
  } catch (const std::exception& e) {
    // The pair gets a failed pose with the reason; the stage starts afresh (its state may be
    // broken), and the pipeline goes on.
    w.m.status = MeasureStatus::PoseFailed;
    w.m.n_targets = 0;
    w.m.reason.assign("measurement stage threw: ");
    w.m.reason.append(e.what(), std::min<std::size_t>(std::strlen(e.what()), 200));
    count(Reason::StageRestarted, "worker " + std::to_string(index) + ", pair " + std::to_string(f.seq) + ": " +
                                      e.what() + " — stage '" + w.stage->name() + "' restarted");
    w.stage = factory_();
  }
}

void Daemon::countMeasurement(const Measurement& m, const LegLookup& legs, std::int64_t seq) {
  if (m.status == MeasureStatus::Ok) {
    counters_.frames_measured.fetch_add(1);
  } else {
    counters_.frames_invalid.fetch_add(1);
    count(m.status == MeasureStatus::TooFewTargets   ? Reason::PoseTooFewTargets
          : m.status == MeasureStatus::Triangulation ? Reason::PoseTriangulation
                                                     : Reason::PoseFailed,
          "pair " + std::to_string(seq) + ": " + m.reason);
  }
  if (legs.status == LegLookupStatus::Unavailable) counters_.reasons.add(Reason::PoseLegsUnavailable);
  countDetections(counters_.reasons, m.counts);
}

void Daemon::publishDetections(Worker& w, std::int64_t utime, std::int64_t seq,
                               const std::array<std::int64_t, 2>& exposure) {
  fillStereoDetections(w.m, utime, seq, exposure, sources_, cfg_.width, cfg_.height, w.stage->name(),
                       detector_.digest, w.det);
  w.publish(statusLcm(), cfg_.channels.detections, w.det);
}

// The detect role's pair: its detections published (or why the images were refused), the counters.
void Daemon::countDetected(Worker& w, std::int64_t utime, std::int64_t seq, const std::array<std::int64_t, 2>& exposure,
                           std::int64_t received, std::int64_t t_measured) {
  countDetections(counters_.reasons, w.m.counts);
  if (w.m.status == MeasureStatus::Ok) {
    counters_.frames_measured.fetch_add(1);
    publishDetections(w, utime, seq, exposure);
  } else {
    counters_.frames_invalid.fetch_add(1);
    count(Reason::PoseFailed, "pair " + std::to_string(seq) + ": " + w.m.reason);
  }
  const std::int64_t t_done = steadyMicros();
  latency_[static_cast<std::size_t>(Stage::Publish)].add(t_done - t_measured);
  latency_[static_cast<std::size_t>(Stage::Total)].add(t_done - received);
}

stewart::daemon_status_t Daemon::makeStatus() {
  using S = stewart::daemon_status_t;
  S st;
  const std::int64_t now = steadyMicros();
  st.utime = wallMicros();
  st.uptime_s = static_cast<double>(now - started_us_) * 1e-6;
  const std::int64_t li = last_image_us_.load(), ll = last_legs_us_.load();
  st.image_age_us = li < 0 ? -1 : now - li;
  st.legs_age_us = ll < 0 ? -1 : now - ll;
  st.cameras = li < 0 ? S::LINK_NEVER_SEEN : (now - li > cfg_.camera_silent_us ? S::LINK_SILENT : S::LINK_OK);
  st.legs = ll < 0 ? S::LINK_NEVER_SEEN : (now - ll > cfg_.legs_silent_us ? S::LINK_SILENT : S::LINK_OK);
  if (role_ == Role::Detect) st.legs = S::LINK_OK;  // not listened to: the detect role needs only the images
  if (st.cameras == S::LINK_OK && st.legs == S::LINK_OK) st.state = S::STATE_RUNNING;
  else if (st.cameras == S::LINK_SILENT || st.legs == S::LINK_SILENT) st.state = S::STATE_DEGRADED;
  else st.state = S::STATE_STARTING;
  std::string msg;
  const auto link = [&](const char* what, std::int8_t s, std::int64_t age, std::int64_t limit, const std::string& ch) {
    if (s == S::LINK_NEVER_SEEN) msg += std::string(what) + ": nothing received yet on " + ch + "; ";
    if (s == S::LINK_SILENT)
      msg += std::string(what) + ": silent for " + std::to_string(age / 1000) + " ms (> " + std::to_string(limit / 1000) +
             " ms) on " + ch + " — check the publisher and the network; ";
  };
  link(input() == InputMode::Detections ? "detections" : "cameras", st.cameras, st.image_age_us, cfg_.camera_silent_us,
       inputChannels());
  link("legs", st.legs, st.legs_age_us, cfg_.legs_silent_us, cfg_.channels.legs);
  st.message = msg.empty() ? "ok" : msg.substr(0, msg.size() - 2);
  if (faulted_.load()) st.message = "FAULT: " + fault() + (msg.empty() ? "" : "; " + st.message);
  if (calibration_) counters_.reasons.set(Reason::CalibrationFeedOverwritten, calibration_->feed().overwritten());

  st.frames_in = counters_.frames_in.load();
  st.frames_dropped = queue_ ? queue_->dropped() : 0;
  st.frames_measured = counters_.frames_measured.load();
  st.frames_invalid = counters_.frames_invalid.load();
  st.image_messages_in = counters_.image_messages_in.load();
  st.decode_errors = counters_.decode_errors.load();
  st.leg_messages_in = counters_.leg_messages_in.load();
  st.leg_messages_rejected = counters_.leg_messages_rejected.load();
  for (std::size_t i = 1; i < kReasonCount; ++i) {
    st.reason.push_back(reasonName(static_cast<Reason>(i)));
    st.reason_count.push_back(counters_.reasons.count[i].load());
  }
  st.n_reasons = static_cast<std::int32_t>(st.reason.size());
  st.stereo_queue_depth = queue_ ? queue_->depth() : 0;
  st.stereo_queue_capacity = cfg_.stereo_queue_capacity;
  st.leg_buffer_fill = legs_ ? legs_->size() : 0;
  st.leg_buffer_capacity = cfg_.leg_buffer_capacity;
  for (std::size_t i = 0; i < latency_.size(); ++i) {
    const LatencySummary s = latency_[i].takeSummary();
    st.stage.push_back(stageName(static_cast<Stage>(i)));
    st.stage_samples.push_back(s.samples);
    st.latency_p50_us.push_back(s.p50_us);
    st.latency_p99_us.push_back(s.p99_us);
    st.latency_max_us.push_back(s.max_us);
  }
  st.n_stages = static_cast<std::int32_t>(st.stage.size());
  return st;
}

void Daemon::statusLoop() {
  using S = stewart::daemon_status_t;
  std::unique_lock<std::mutex> lock(status_mutex_);
  auto next = std::chrono::steady_clock::now() + std::chrono::microseconds(cfg_.status_period_us);
  while (!stopping_) {
    if (status_cv_.wait_until(lock, next, [&] { return stopping_; })) break;
    next += std::chrono::microseconds(cfg_.status_period_us);
    lock.unlock();
    inject("status");
    const S st = makeStatus();
    statusLcm().publish(role_ == Role::Detect ? cfg_.channels.detect_status : cfg_.channels.status, &st);
    if (st.state != last_state_ || st.cameras != last_cameras_ || st.legs != last_legs_) {
      if (st.state == S::STATE_RUNNING) spdlog::info(role_ == Role::Detect ? "running: cameras alive" : "running: cameras and legs alive");
      else spdlog::warn("{}", st.message);
      last_state_ = st.state;
      last_cameras_ = st.cameras;
      last_legs_ = st.legs;
    }
    spdlog::debug("status: in {} dropped {} measured {} invalid {} decode errors {} legs {}", st.frames_in,
                  st.frames_dropped, st.frames_measured, st.frames_invalid, st.decode_errors, st.leg_messages_in);
    lock.lock();
  }
}

}  // namespace stewart::daemon
