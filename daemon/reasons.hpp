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
  // Stereo queue
  FrameDroppedQueueFull,   ///< the vision could not keep up; oldest pair dropped
  // Leg readings
  LegBadFingerprint,
  LegTruncated,
  LegNonFinite,            ///< NaN / inf among q_1…q_6 (refused)
  LegDuplicateSeq,         ///< seq seen before (refused)
  LegOutOfOrderSeq,        ///< seq older than the newest (kept, inserted by utime)
  LegOverwritten,          ///< ring buffer full: the oldest reading was overwritten
  // Measurement
  PoseTooFewTargets,
  PoseTriangulation,
  PoseFailed,
  PoseLegsUnavailable,     ///< no leg readings at the pair's utime (pose still published)
  // Calibration loop
  CommandInvalid,          ///< a command message that does not decode as stewart.command_t
  kCount
};

inline constexpr std::size_t kReasonCount = static_cast<std::size_t>(Reason::kCount);

/// "image.unknown_pixel_format" etc.; "none" for Reason::None.
const char* reasonName(Reason r);

/// One atomic counter per reason; written by any thread, read by the status thread.
struct ReasonCounters {
  std::array<std::atomic<std::int64_t>, kReasonCount> count{};
  /// Increments and returns the new value.
  std::int64_t add(Reason r) { return count[static_cast<std::size_t>(r)].fetch_add(1, std::memory_order_relaxed) + 1; }
  std::int64_t get(Reason r) const { return count[static_cast<std::size_t>(r)].load(std::memory_order_relaxed); }
};

}  // namespace stewart::daemon
