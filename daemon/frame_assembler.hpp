// The one place where input messages become what the measurement needs, for
// live (daemon.cpp) and replay (replay.cpp) alike — only where the bytes come
// from differs:
//   bot_core.images_t with one LEFT and one RIGHT      ─┐
//   two bot_core.image_t halves within the tolerance   ─┴─> stereo pair, 8-bit grey, calibrated size
//   stewart.stereo_detections_t (input.mode detections) ──> both cameras' detections (same digest, size)
//   stewart.leg_readings_t                              ──> LegSample (validated further by LegBuffer)
// and the one function that turns a measurement into the calibration loop's
// FrameRecord. Buffers are the caller's or allocated at construction; nothing is
// allocated per message on the raw-pixel paths.
#pragma once

#include "daemon/calibration_loop.hpp"
#include "daemon/config.hpp"
#include "daemon/detections_wire.hpp"
#include "daemon/image_decode.hpp"
#include "daemon/image_view.hpp"
#include "daemon/leg_buffer.hpp"
#include "daemon/measurement_stage.hpp"
#include "daemon/reasons.hpp"

#include <opencv2/core.hpp>
#include <stewart/leg_readings_t.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

namespace stewart::daemon {

/// What became of one image_t half.
struct HalfResult {
  Reason refused = Reason::None;  ///< the message itself was refused (decode, size, format)
  bool complete = false;          ///< both halves are staged: takePair() now
  int unpaired = 0;               ///< earlier halves given up by this one (ImageUnpaired each)
  std::string unpaired_detail;    ///< which and why (the last one)
};

class FrameAssembler {
 public:
  explicit FrameAssembler(const DaemonConfig& cfg);

  /// A bot_core.images_t: its one LEFT and one RIGHT decoded into `left`/`right`
  /// (allocated at the calibrated size). Reason::None and `utime` set, or why it
  /// was refused (detail() says more). `borrow`: GRAY images become headers into
  /// `data` instead of copies (decodeToGrey; replay keeps the message while the pair lives).
  Reason images(const void* data, std::size_t size, cv::Mat& left, cv::Mat& right, std::int64_t& utime,
                bool borrow = false);
  /// A bot_core.image_t of camera 0 (LEFT) or 1 (RIGHT), received at `received_us`.
  HalfResult half(int camera, const void* data, std::size_t size, std::int64_t received_us);
  /// After half() said complete: the staged pair into `left`/`right` (buffers exchanged,
  /// no copy); its utime is the LEFT image's, received the earlier of the two.
  void takePair(cv::Mat& left, cv::Mat& right, std::int64_t& utime, std::int64_t& received_us);
  /// A stewart.stereo_detections_t (input.mode detections): both cameras' targets into `out` and what
  /// their detector withheld into `counts`; refused when its settings digest is not ours (detail() says
  /// both) or its image size is not the calibration's.
  Reason detections(const void* data, std::size_t size, std::array<vision::Detections, 2>& out,
                    std::array<DetectionCounts, 2>& counts, std::int64_t& utime);
  /// Each image's own utime (0 LEFT, 1 RIGHT) of the last pair images(), takePair() or detections() gave.
  const std::array<std::int64_t, 2>& exposureUtimes() const { return exposure_; }
  /// A stewart.leg_readings_t.
  Reason legs(const void* data, std::size_t size, LegSample& out);

  /// The text of the last refusal (which field, which values).
  const std::string& detail() const { return detail_; }

 private:
  DaemonConfig cfg_;
  ImagesView images_view_;
  ImageView half_view_;
  ImageDecodeScratch scratch_;
  stewart::leg_readings_t legs_msg_;
  stewart::stereo_detections_t detections_msg_;
  DetectionsExpected expected_;  ///< input.mode detections: our digest and the calibrated size
  std::array<std::int64_t, 2> exposure_{};
  std::array<cv::Mat, 2> half_;  ///< staged halves (image_pair input)
  std::array<std::int64_t, 2> half_utime_{}, half_received_{};
  std::array<bool, 2> half_valid_{};
  std::string detail_;
};

/// The calibration loop's record of one pair: its measurement and the legs at its utime.
void fillFrameRecord(const Measurement& m, const LegLookup& legs, std::int64_t utime, std::int64_t seq,
                     FrameRecord& r);

}  // namespace stewart::daemon
