// Frame-to-frame tracking of targets with ViSP's vpDot2 over zero-copy vpImage
// views of the frame buffer, refined to the detector's sub-pixel centre.
//
// Per frame: every K-th frame (and the first) is a full detection; in between,
// each track's vpDot2 follows its dot within its region, the detector's
// refine() gives the sub-pixel centre and re-reads the ring (a coded track
// that reads another ID is treated as lost, so a track never silently jumps to
// a wrong target); a lost target is searched again by the detector in a
// window around its last position. Output: the same TargetDetection type.
#pragma once

#include "vision/target_detection.hpp"
#include "vision/targets/detector.hpp"

#include <opencv2/core.hpp>
#include <visp3/blob/vpDot2.h>
#include <visp3/core/vpImage.h>

#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

namespace stewart::vision::targets {

struct TrackerOptions {
  DetectorOptions detector;      ///< for full and windowed re-detection and refinement
  int redetect_every = 30;       ///< K: a full detection every K frames (≥ 1)
  double search_window = 4.0;    ///< re-detection window half-size, in dot semi-major axes
  bool refine = true;            ///< sub-pixel refinement after vpDot2 (else vpDot2's centre of gravity)
  /// A coded target lost and not found again in its window: the same frame gets a full
  /// detection (its result is the frame's output), and targets a full detection no longer
  /// finds stop being tracked. Off: a lost track is searched in its window frame after frame.
  bool redetect_on_loss = false;
};

struct TrackerCounters {
  std::int64_t frames = 0, full_detections = 0, tracked = 0, lost = 0, recovered = 0;
  std::int64_t loss_redetections = 0;  ///< full detections caused by a loss (redetect_on_loss)
};

class TargetTracker {
 public:
  explicit TargetTracker(const TrackerOptions& options = {});
  ~TargetTracker();
  TargetTracker(const TargetTracker&) = delete;
  TargetTracker& operator=(const TargetTracker&) = delete;

  /// Adds a plain (uncoded) dot to follow, with a caller-chosen id, from its
  /// detection (family PlainDot; e.g. from a detector with decode = false).
  void addDot(int id, const TargetDetection& dot, Polarity polarity);

  /// Processes one 8-bit grey frame (CV_8UC1); returns the current targets
  /// (valid until the next call).
  const Detections& update(const cv::Mat& grey);

  const TrackerCounters& counters() const { return counters_; }
  std::size_t trackCount() const { return tracks_.size(); }

 private:
  struct Track;
  void startTrack(const RefineResult& r, int id, bool coded);
  bool follow(const cv::Mat& grey, Track& t);
  bool recover(const cv::Mat& grey, Track& t);
  void fullDetection(const cv::Mat& grey, std::int64_t now);

  TrackerOptions options_;
  RingTargetDetector detector_;  ///< coded targets
  RingTargetDetector plain_;     ///< plain dots (decode = false)
  std::vector<std::pair<int, RefineResult>> pending_dots_;
  TrackerCounters counters_;
  vpImage<unsigned char> view_;  ///< zero-copy view of the current frame
  cv::Mat contiguous_;           ///< used only when a frame is not contiguous
  std::vector<std::unique_ptr<Track>> tracks_;
  Detections out_;
  std::int64_t frame_ = 0;
};

}  // namespace stewart::vision::targets
