// "Stereo pair → pose" (§4, Eq. 15–19) as one model/data pair, the way the daemon,
// the commands and the simulator's checks measure: the [V1] ring-target detector (or
// the [V3] tracker) on both grey images, then the pose chain of pose_measurement.hpp
// (triangulation → clusters {bb}, {aa}, {ee} → bb_T_aa, Eq. 16 → B_T_A, Eq. 17–19,
// with covariance). bb_T_ee (Eq. 15) is the surveyed one of the model, or is averaged
// online from the first pairs that see {bb} and {ee} (measureBbTee); meanwhile the
// pose goes through {bb} directly.
//
//   const StereoPoseModel model = makeStereoPoseModel(rig, layout, options);  // constant, shareable
//   StereoPoseData data(model);                                              // one per thread of use
//   const StereoPoseResult& r = measureStereoPose(model, data, left, right);  // images or detections
//
// After warm-up (the online bb_T_ee, the detectors' and the result's buffers) a call
// allocates nothing.
#pragma once

#include "vision/stereo/pose_measurement.hpp"
#include "vision/stereo/stereo_pose_options.hpp"
#include "vision/targets/detector.hpp"

#include <opencv2/core.hpp>

#include <array>
#include <memory>
#include <string>
#include <vector>

namespace stewart::vision {

namespace targets {
class TargetTracker;
}

struct StereoPoseModel {
  StereoPoseOptions options;
  /// Rig, layout, the clusters' nominal geometry, the surveyed bb_T_ee (options.bb_T_ee_path)
  /// and its chain, options.reference_window.
  PoseMeasurementModel pose;
  targets::DetectorOptions detector;  ///< N and scheme of the layout, options' polarity and thresholds
};

/// Reads options.bb_T_ee_path (ConfigError on a malformed file).
StereoPoseModel makeStereoPoseModel(const StereoRig& rig, const TargetLayout& layout, const StereoPoseOptions& options);

/// The ring detector's options for a layout: its N and scheme, `options`' polarity and thresholds.
targets::DetectorOptions detectorOptionsFor(const TargetLayout& layout, const StereoPoseOptions& options);

struct StereoPoseResult {
  /// Status (PoseStatus::Ok, the reasons of measurePose, or InvalidImages), cam_T of the
  /// clusters, bb_T_aa (Eq. 16), B_T_A and its pose t_m, (α_m, β_m, γ_m) with covariance (Eq. 17–19).
  PoseMeasurement measurement;
  std::string reason;                      ///< empty when measurement.ok()
  std::array<Detections, 2> detections;    ///< per camera: 0 left, 1 right
  std::array<DetectionCounts, 2> counts;   ///< per camera
  std::vector<int> target_ids;             ///< targets triangulated (the data's points that are ok)
  bool bb_T_ee_measured = false;           ///< this pair completed the online bb_T_ee (Eq. 15)
  bool ok() const { return measurement.ok(); }
};

struct StereoPoseData {
  explicit StereoPoseData(const StereoPoseModel& model);
  ~StereoPoseData();
  StereoPoseData(const StereoPoseData&) = delete;
  StereoPoseData& operator=(const StereoPoseData&) = delete;

  PoseMeasurementData pose;  ///< `pose.points`: the triangulated targets of the last pair
  struct Camera {
    std::unique_ptr<targets::RingTargetDetector> detector;  ///< full detection of every image
    std::unique_ptr<targets::TargetTracker> tracker;        ///< options.tracking_redetect_every > 0
  };
  std::array<Camera, 2> camera;
  BbTee bb_T_ee;  ///< measured online (Eq. 15); used when the model has none
  std::vector<std::vector<TriangulatedPoint>> warmup;  ///< pairs seeing {bb} and {ee}, until bb_T_ee
  StereoPoseResult result;
};

/// Two grey images → pose: checkImages, detectCamera(0), detectCamera(1), measureDetected.
const StereoPoseResult& measureStereoPose(const StereoPoseModel& m, StereoPoseData& d, const cv::Mat& left,
                                          const cv::Mat& right);
/// Both cameras' detections (from files, another host, …) → pose.
const StereoPoseResult& measureStereoPose(const StereoPoseModel& m, StereoPoseData& d, const Detections& left,
                                          const Detections& right);

/// The steps of the image call, for a caller that detects the two cameras on two threads
/// (each camera touches only its own members of `d`, so detectCamera(0) and detectCamera(1)
/// may run at once). checkImages clears the result and, when the images are not two CV_8UC1
/// images of the calibrated sizes, sets InvalidImages with its reason and returns false.
bool checkImages(const StereoPoseModel& m, StereoPoseData& d, const cv::Mat& left, const cv::Mat& right);
/// One camera's targets (0 left, 1 right) into d.result.detections[camera] and its counts.
void detectCamera(const StereoPoseModel& m, StereoPoseData& d, int camera, const cv::Mat& image);
/// d.result.detections → pose; advances the online bb_T_ee.
const StereoPoseResult& measureDetected(const StereoPoseModel& m, StereoPoseData& d);

/// bb_T_ee known: surveyed (the model's) or measured online (the data's).
bool haveBbTee(const StereoPoseModel& m, const StereoPoseData& d);
/// True while a pair's result depends on the pairs before it: the online bb_T_ee is still
/// being averaged, the reference window is on, or the tracker follows the targets.
bool dependsOnEarlierPairs(const StereoPoseModel& m, const StereoPoseData& d);

}  // namespace stewart::vision
