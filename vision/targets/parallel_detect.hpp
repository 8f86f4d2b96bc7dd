// Full-frame ring-target detection on several threads for big images (e.g.
// 24 MP photographs): the frame is cut into horizontal strips that overlap by
// the largest target's extent plus half the candidate stage's box-mean window
// (so every target lies whole in the strip that owns its dot centre and sees
// the same threshold there), each strip is searched by its own RingTargetDetector
// on its own thread, its own targets are kept, and the union is resolved once (one detection per target, duplicate IDs withheld), so
// the result equals RingTargetDetector::detect() on the whole frame.
#pragma once

#include "vision/targets/detector.hpp"

#include <memory>
#include <vector>

namespace stewart::vision::targets {

class ParallelRingDetector {
 public:
  /// threads >= 1; 1 runs detect() on the calling thread.
  ParallelRingDetector(const DetectorOptions& options, int threads);
  const Detections& detect(const cv::Mat& grey);
  const RejectCounts& rejects() const { return rejects_; }
  const Detections& duplicateIds() const { return main_->duplicateIds(); }
  int threads() const { return static_cast<int>(workers_.size()); }

 private:
  std::vector<std::unique_ptr<RingTargetDetector>> workers_;
  std::unique_ptr<RingTargetDetector> main_;
  std::vector<Detections> found_;
  Detections all_;
  RejectCounts rejects_;
};

}  // namespace stewart::vision::targets
