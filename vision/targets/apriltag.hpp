// The alternative target family: AprilTag 36h11 through ViSP's
// vpDetectorAprilTag, delivering the shared TargetDetection type (ID, centre,
// quality) so that everything downstream works unchanged.
#pragma once

#include "vision/target_detection.hpp"

#include <opencv2/core.hpp>

#include <memory>

class vpDetectorAprilTag;

namespace stewart::vision::targets {

struct AprilTagOptions {
  float quad_decimate = 1.0f;     ///< AprilTag quad decimation (1 = full resolution; 2 is faster, less precise)
  int threads = 1;
  /// Standard deviation (px) reported for the centre of a detected tag; the
  /// default is the per-axis error measured on renders in tests/vision/targets/test_apriltag.cpp
  /// (RMS 0.042 px over both axes, i.e. ≈ 0.03 px per axis)
  /// (ViSP 3.5 exposes no per-tag uncertainty or decision margin).
  double centre_sigma_px = 0.03;
};

class AprilTagDetector {
 public:
  explicit AprilTagDetector(const AprilTagOptions& options = {});
  ~AprilTagDetector();
  AprilTagDetector(const AprilTagDetector&) = delete;
  AprilTagDetector& operator=(const AprilTagDetector&) = delete;

  /// Tags of an 8-bit grey image (CV_8UC1; others give no detections), sorted
  /// by ID. Centre: the intersection of the tag's diagonals (the exact image of
  /// the square's centre under perspective); semi_major / semi_minor: half the
  /// longer / shorter diagonal, angle: direction of the longer one; quality 1.
  const Detections& detect(const cv::Mat& grey);

 private:
  AprilTagOptions options_;
  std::unique_ptr<vpDetectorAprilTag> detector_;
  Detections out_;
};

}  // namespace stewart::vision::targets
