// Configuration of the target family and its detector, from YAML (the
// `targets:` section of a rig or daemon configuration), and a detector that
// dispatches to the configured family: ring-coded targets (schneider or
// cctdecode) or AprilTag 36h11. Both deliver the same TargetDetection type.
//
//   targets:
//     family: ring              # ring | apriltag36h11
//     scheme: schneider         # schneider | cctdecode (ring only)
//     bits: 14                  # 8, 10, 12, 14, 16 (ring only)
//     polarity: auto            # auto | light | dark (ring only)
//     min_dot_diameter_px: 9
//     max_dot_diameter_px: 120
//     min_contrast: 30
//     correct_perspective: true
//     redetect_every: 30        # tracking: full detection every K frames
//     apriltag: {quad_decimate: 1.0, threads: 1}
#pragma once

#include "common/yaml_util.hpp"
#include "vision/targets/apriltag.hpp"
#include "vision/targets/detector.hpp"
#include "vision/targets/tracker.hpp"

#include <memory>
#include <string>

namespace stewart::vision::targets {

struct TargetConfig {
  TargetFamily family = TargetFamily::RingCodeSchneider;  ///< RingCode* or AprilTag36h11
  DetectorOptions ring;
  AprilTagOptions apriltag;
  int redetect_every = 30;

  TrackerOptions trackerOptions() const;
};

/// Reads a `targets:` mapping; every key is optional. Errors: ConfigError with
/// file:line: key: what is wrong — what to do. Unknown and duplicate keys of the section are
/// warned through yaml::warn (the document's other keys are its caller's).
TargetConfig loadTargetConfig(const yaml::Ctx& node);

/// Detects the configured family in an 8-bit grey image.
class FamilyDetector {
 public:
  explicit FamilyDetector(const TargetConfig& config);
  const Detections& detect(const cv::Mat& grey);
  TargetFamily family() const { return config_.family; }
  /// The ring-target detector (nullptr for AprilTag): its rejects() and duplicateIds() of the last image.
  const RingTargetDetector* ring() const { return ring_.get(); }

 private:
  TargetConfig config_;
  std::unique_ptr<RingTargetDetector> ring_;
  std::unique_ptr<AprilTagDetector> apriltag_;
};

}  // namespace stewart::vision::targets
