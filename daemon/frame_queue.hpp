// The bounded stereo queue between the LCM receive thread and the vision
// workers (DESIGN.md, real-time path). All frames are allocated at start-up:
// a pool of capacity + workers + 1 slots, so the receive thread always finds a
// free slot; when the queue is full the oldest queued pair is dropped (counted).
#pragma once

#include "vision/target_detection.hpp"

#include <opencv2/core.hpp>

#include <array>

#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <vector>

namespace stewart::daemon {

struct StereoFrame {
  std::int64_t utime = 0;       ///< capture time (µs since the epoch)
  std::int64_t seq = 0;         ///< pair counter of the daemon
  std::int64_t received_us = 0; ///< steady clock: message received
  std::int64_t queued_us = 0;   ///< steady clock: pushed into the queue
  cv::Mat left, right;          ///< CV_8UC1, calibrated size (empty with input.mode detections)
  std::array<std::int64_t, 2> exposure_utime{};  ///< each image's own utime (0 LEFT, 1 RIGHT)
  /// input.mode detections: the pair's targets and what their detector withheld, per camera.
  std::array<vision::Detections, 2> detections;
  std::array<vision::DetectionCounts, 2> counts;
};

class FrameQueue {
 public:
  /// width, height 0: no image buffers (input.mode detections); detection capacity for `max_targets` per camera.
  FrameQueue(int capacity, int consumers, int width, int height, int max_targets = 128);

  /// A free slot for the producer (never null with the pool sized as above).
  StereoFrame* acquire();
  /// Returns a slot that was not pushed (refused input) or was processed.
  void release(StereoFrame* f);
  /// Queues a filled slot; drops (and returns true) the oldest one when full,
  /// telling its seq in `dropped_seq`.
  bool push(StereoFrame* f, std::int64_t* dropped_seq = nullptr);
  /// Next frame for a consumer; null when stop() was called and nothing is queued.
  StereoFrame* pop();
  void stop();

  int depth() const;
  int capacity() const { return capacity_; }
  std::int64_t dropped() const;

 private:
  int capacity_;
  std::vector<StereoFrame> pool_;
  std::vector<StereoFrame*> free_;   ///< reserved to pool size
  std::vector<StereoFrame*> ring_;   ///< capacity_ entries
  int head_ = 0, size_ = 0;
  std::int64_t dropped_ = 0;
  bool stopped_ = false;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
};

}  // namespace stewart::daemon
