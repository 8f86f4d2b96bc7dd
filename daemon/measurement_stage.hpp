// The measurement stage of the pipeline: one stereo pair of 8-bit grey images
// in, the measured platform pose B_T_A (B_T_bb · bb_T_aa · (A_T_aa)⁻¹, bb_T_aa by
// Eq. 16; t_m and (α_m, β_m, γ_m) by Eq. 17–19) with its covariance, the targets
// used and a status with its reason out. Each vision worker owns one stage
// (its buffers are its own: no locking, no allocation per frame after warm-up).
//
// Implementations: CodedTargetStage (daemon/coded_target_stage.hpp: vision's
// "stereo pair → pose" unit, vision/stereo/stereo_pose.hpp); stages of test rigs
// register by name (daemon/stage_registry.hpp).
#pragma once

#include "daemon/stage_registry.hpp"
#include "kinematics/pose.hpp"
#include "kinematics/types.hpp"
#include "vision/target_detection.hpp"

#include <opencv2/core.hpp>

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

namespace stewart::daemon {

enum class MeasureStatus : std::int8_t {
  Ok = 0,             ///< = measured_pose_t.STATUS_OK
  TooFewTargets = 1,  ///< = STATUS_TOO_FEW_TARGETS
  Triangulation = 2,  ///< = STATUS_TRIANGULATION
  PoseFailed = 3,     ///< = STATUS_POSE_FAILED
  InvalidInput = 4,   ///< = STATUS_INVALID_INPUT
};

/// What the ring detector withheld and what the tracker did on one image (or a pair, summed).
using DetectionCounts = vision::DetectionCounts;

struct StereoInput {
  const cv::Mat* left = nullptr;   ///< CV_8UC1
  const cv::Mat* right = nullptr;  ///< CV_8UC1
  std::int64_t utime = 0;
  /// input.mode detections: both cameras' detections (0 LEFT, 1 RIGHT) instead of the images, and what
  /// their detector withheld (stewart.stereo_detections_t, daemon/detections_wire.hpp).
  const std::array<vision::Detections, 2>* detections = nullptr;
  const std::array<DetectionCounts, 2>* detection_counts = nullptr;
  /// The detect role: only the detections (Measurement::detections, camera_counts), no pose.
  bool detect_only = false;
};

/// Largest number of targets a stage reports (fixed-size result, no allocation).
inline constexpr int kMaxTargets = 128;

struct Measurement {
  MeasureStatus status = MeasureStatus::InvalidInput;
  std::string reason;            ///< capacity reserved by the worker; short texts only
  Pose pose;                     ///< B_T_A: t_m (mm) and (α_m, β_m, γ_m) (rad), Eq. 17–19
  Eigen::Quaterniond quaternion = Eigen::Quaterniond::Identity();
  Mat6 covariance = Mat6::Zero();///< of (x, y, z, α, β, γ)
  double rms_residual_mm = 0;
  int n_targets = 0;
  std::array<int, kMaxTargets> target_ids{};
  DetectionCounts counts;                     ///< both cameras summed
  std::array<DetectionCounts, 2> camera_counts;  ///< per camera (0 LEFT, 1 RIGHT)
  /// Per camera (0 LEFT, 1 RIGHT), for the detections channel.
  std::array<vision::Detections, 2> detections;
};

class MeasurementStage {
 public:
  virtual ~MeasurementStage() = default;
  virtual const char* name() const = 0;
  /// Measures one pair; never throws for bad images (status + reason instead).
  virtual void measure(const StereoInput& in, Measurement& out) = 0;
  /// True while a pair's result depends on the pairs before it (tracking,
  /// warm-up): replay then measures every pair, else only the ones it needs.
  virtual bool stateful() const { return true; }
};


}  // namespace stewart::daemon
