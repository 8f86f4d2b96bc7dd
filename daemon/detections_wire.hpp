// The detections boundary of the pipeline ([D4] item 1): a stereo pair's targets as one
// stewart.stereo_detections_t, filled by the detect role (`stewart-calibd --role detect`, or any
// daemon with publish_detections) and read back by a calibration daemon with input.mode: detections.
// Every field of vision::TargetDetection the stereo pose reads goes over the wire as it is (IEEE
// doubles, LCM's big-endian encoding round-trips them exactly), so the pose measured from the
// message is bit for bit the pose measured from the images.
//
// The detector settings digest: a detection made with other settings (another N, polarity,
// threshold, tracking …) would silently give other poses; the receiver compares the sender's
// digest with its own and refuses the pair (detections.settings_mismatch) when they differ.
#pragma once

#include "daemon/config.hpp"
#include "daemon/measurement_stage.hpp"
#include "daemon/reasons.hpp"

#include <stewart/stereo_detections_t.hpp>

#include <array>
#include <cstdint>
#include <string>

namespace stewart::vision {
struct StereoPoseModel;
}

namespace stewart::daemon {

struct DetectorSettings {
  std::string text;    ///< every setting that changes a detection, "key=value" separated by spaces
  std::string digest;  ///< "fnv1a64:" + 16 hex digits of `text`
};

/// The coded-target stage's settings: the ring detector's options (N and scheme of the layout,
/// measurement.coded_targets' polarity and thresholds, the detector's defaults) and the tracking.
DetectorSettings detectorSettings(const vision::StereoPoseModel& model);
/// The same from a configuration (reads target_layout); for a registered stage "stage=NAME".
DetectorSettings detectorSettings(const DaemonConfig& cfg);

/// The source names of the two cameras for a layout: "STEWART_STEREO:LEFT" / ":RIGHT" (images_t)
/// or the left / right image_t channels (image_pair).
std::array<std::string, 2> cameraSources(const DaemonConfig& cfg);

/// One pair's detections of `m` (Measurement::detections, camera_counts) into `d`; keeps the vectors' capacity.
void fillStereoDetections(const Measurement& m, std::int64_t utime, std::int64_t seq,
                          const std::array<std::int64_t, 2>& exposure_utime, const std::array<std::string, 2>& sources,
                          int width, int height, const char* stage, const std::string& digest,
                          stewart::stereo_detections_t& d);

/// What the receiver needs of a decoded message. Reason::None, or why it is refused (`detail` says which
/// field and which values, and what to do).
struct DetectionsExpected {
  std::string digest, settings_text;  ///< ours
  int width = 0, height = 0;          ///< the calibrated image size
};
Reason readStereoDetections(const stewart::stereo_detections_t& msg, const DetectionsExpected& expected,
                            std::array<vision::Detections, 2>& out, std::array<DetectionCounts, 2>& counts,
                            std::array<std::int64_t, 2>& exposure_utime, std::string& detail);

}  // namespace stewart::daemon
