// Every reason the daemon counts: bad input, drops and failed measurements
// (DESIGN.md, Errors and bad input). Each is a counter in the status heartbeat,
// named "<area>.<what>" (e.g. "image.unknown_pixel_format").
#pragma once

#include <array>
#include <atomic>
#include <cstdint>

namespace stewart::daemon {

enum class Reason : std::uint8_t {
  None = 0,
  // Image messages (refused before the queue)
  ImageBadFingerprint,     ///< not a bot_core.images_t / image_t (wrong type on the channel)
  ImageTruncated,          ///< shorter than its own length fields say
  ImageSizeMismatch,       ///< size ≠ row_stride × height, or row_stride < width × bytes per pixel
  ImageCalibrationMismatch,///< width × height differ from the calibrated cameras
  ImageUnknownPixelFormat, ///< pixel format the daemon cannot convert to 8-bit grey
  ImageCorruptCompressed,  ///< JPEG / PNG payload that does not decode
  ImageMissingLeftRight,   ///< images_t without exactly one LEFT and one RIGHT
  ImageUnpaired,           ///< image_t mode: a half without partner within the tolerance
  // Detections messages (input.mode: detections; refused before the queue)
  DetectionsBadFingerprint,///< not a stewart.stereo_detections_t
  DetectionsTruncated,     ///< shorter than its own length fields say
  DetectionsInvalid,       ///< cameras not [LEFT, RIGHT], a non-finite value, more targets than kMaxTargets
  DetectionsCalibrationMismatch,  ///< image size differs from the calibrated cameras
  DetectionsSettingsMismatch,     ///< detected with other detector settings (digest differs from ours)
  // Stereo queue
  FrameDroppedQueueFull,   ///< the vision could not keep up; oldest pair dropped
  // Leg readings
  LegBadFingerprint,
  LegTruncated,
  LegNonFinite,            ///< NaN / inf among q_1…q_6 (refused)
  LegDuplicateSeq,         ///< seq seen before (refused)
  LegOutOfOrderSeq,        ///< seq older than the newest (kept, inserted by utime)
  LegOverwritten,          ///< ring buffer full: the oldest reading was overwritten
  LegPublisherRestart,     ///< seq started again with a newer utime: new epoch (kept)
  LegClockBackwards,       ///< utime jumped back by more than the late limit: new epoch (kept)
  // Measurement
  PoseTooFewTargets,
  PoseTriangulation,
  PoseFailed,
  PoseLegsUnavailable,     ///< no leg readings at the pair's utime (pose still published)
  StageRestarted,          ///< the measurement stage threw on a pair: failed pose, new stage
  // Ring-target detection (counted per detection, both cameras; the pose may still be measured)
  TargetsGeometry,         ///< ring arcs off the N-segment grid: a target of another N, withheld
  TargetsOverlap,          ///< rings overlapping another target's dot, withheld
  TargetsDuplicateId,      ///< one ID read at two places of one image: all of them withheld
  TargetsTrackLost,        ///< tracking: a target lost and not found in its window (the pair fully detected)
  // Calibration loop
  CommandInvalid,          ///< a command message that does not decode as stewart.command_t
  CalibrationFeedOverwritten,  ///< the calibration thread fell behind: oldest frame events overwritten
  CalibrationFrameLost,    ///< a pair never reached the calibration loop (seq gap)
  CalibrationFrameLate,    ///< a pair reached it after later ones had been given out (ignored)
  ForeignPoseRequest,      ///< another daemon's pose request or driving schedule status (ours is not driven)
  ForeignPoseRequestInvalid,  ///< a message on the pose-request / schedule-status channel that does not decode
  kCount
};

inline constexpr std::size_t kReasonCount = static_cast<std::size_t>(Reason::kCount);

/// "image.unknown_pixel_format" etc.; "none" for Reason::None.
const char* reasonName(Reason r);

/// One atomic counter per reason; written by any thread, read by the status thread.
struct ReasonCounters {
  std::array<std::atomic<std::int64_t>, kReasonCount> count{};
  /// Increments and returns the new value.
  std::int64_t add(Reason r, std::int64_t n = 1) {
    return count[static_cast<std::size_t>(r)].fetch_add(n, std::memory_order_relaxed) + n;
  }
  std::int64_t get(Reason r) const { return count[static_cast<std::size_t>(r)].load(std::memory_order_relaxed); }
  /// For counters kept elsewhere (the calibration feed's, the re-ordering's): their current value.
  void set(Reason r, std::int64_t v) { count[static_cast<std::size_t>(r)].store(v, std::memory_order_relaxed); }
};

}  // namespace stewart::daemon
