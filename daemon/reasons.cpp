#include "daemon/reasons.hpp"

namespace stewart::daemon {

const char* reasonName(Reason r) {
  switch (r) {
    case Reason::None: return "none";
    case Reason::ImageBadFingerprint: return "image.bad_fingerprint";
    case Reason::ImageTruncated: return "image.truncated";
    case Reason::ImageSizeMismatch: return "image.size_mismatch";
    case Reason::ImageCalibrationMismatch: return "image.calibration_mismatch";
    case Reason::ImageUnknownPixelFormat: return "image.unknown_pixel_format";
    case Reason::ImageCorruptCompressed: return "image.corrupt_compressed";
    case Reason::ImageMissingLeftRight: return "image.missing_left_right";
    case Reason::ImageUnpaired: return "image.unpaired";
    case Reason::DetectionsBadFingerprint: return "detections.bad_fingerprint";
    case Reason::DetectionsTruncated: return "detections.truncated";
    case Reason::DetectionsInvalid: return "detections.invalid";
    case Reason::DetectionsCalibrationMismatch: return "detections.calibration_mismatch";
    case Reason::DetectionsSettingsMismatch: return "detections.settings_mismatch";
    case Reason::FrameDroppedQueueFull: return "frame.dropped_queue_full";
    case Reason::LegBadFingerprint: return "legs.bad_fingerprint";
    case Reason::LegTruncated: return "legs.truncated";
    case Reason::LegNonFinite: return "legs.non_finite";
    case Reason::LegDuplicateSeq: return "legs.duplicate_seq";
    case Reason::LegOutOfOrderSeq: return "legs.out_of_order_seq";
    case Reason::LegOverwritten: return "legs.overwritten";
    case Reason::LegPublisherRestart: return "legs.publisher_restart";
    case Reason::LegClockBackwards: return "legs.clock_backwards";
    case Reason::PoseTooFewTargets: return "pose.too_few_targets";
    case Reason::PoseTriangulation: return "pose.triangulation";
    case Reason::PoseFailed: return "pose.failed";
    case Reason::PoseLegsUnavailable: return "pose.legs_unavailable";
    case Reason::StageRestarted: return "pose.stage_restarted";
    case Reason::TargetsGeometry: return "targets.geometry";
    case Reason::TargetsOverlap: return "targets.overlap";
    case Reason::TargetsDuplicateId: return "targets.duplicate_id";
    case Reason::TargetsTrackLost: return "targets.track_lost";
    case Reason::CommandInvalid: return "command.invalid";
    case Reason::CalibrationFeedOverwritten: return "calibration.feed_overwritten";
    case Reason::CalibrationFrameLost: return "calibration.frame_lost";
    case Reason::CalibrationFrameLate: return "calibration.frame_late";
    case Reason::ForeignPoseRequest: return "schedule.foreign_pose_request";
    case Reason::ForeignPoseRequestInvalid: return "schedule.pose_request_invalid";
    case Reason::kCount: break;
  }
  return "unknown";
}

}  // namespace stewart::daemon
