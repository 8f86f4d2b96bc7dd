// The coded-target measurement stage: vision's "stereo pair → pose" unit
// (vision/stereo/stereo_pose.hpp: ring targets on both images → B_T_A, Eq. 15–19,
// with covariance) behind the MeasurementStage interface. The stage adds the right
// camera's detection thread, keeps the bb_T_ee the unit averaged online in the
// session (so that --resume reads it back) and maps the unit's result into a
// daemon::Measurement.
#pragma once

#include "daemon/measurement_stage.hpp"
#include "vision/stereo/stereo_pose.hpp"

#include <condition_variable>
#include <exception>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

namespace stewart::daemon {

class CodedTargetStage : public MeasurementStage {
 public:
  /// `model` is shared by the workers' stages (constant); each stage has its own workspace.
  /// `bb_T_ee_save_path`: where the bb_T_ee measured online is kept (the session's bb_T_ee.yaml).
  explicit CodedTargetStage(std::shared_ptr<const vision::StereoPoseModel> model, bool parallel_cameras = true,
                            std::optional<std::string> bb_T_ee_save_path = std::nullopt);
  ~CodedTargetStage() override;
  const char* name() const override { return "coded_targets"; }
  void measure(const StereoInput& in, Measurement& out) override;
  bool haveBbTee() const { return vision::haveBbTee(*model_, data_); }
  /// Each pair on its own once bb_T_ee is known (and no reference averaging, no tracking).
  bool stateful() const override { return vision::dependsOnEarlierPairs(*model_, data_); }

 private:
  std::shared_ptr<const vision::StereoPoseModel> model_;
  vision::StereoPoseData data_;
  std::optional<std::string> bb_T_ee_save_path_;
  void detectBoth(const cv::Mat& left, const cv::Mat& right);
  void keepBbTee() const;

  // The right camera's detection thread (parallel_cameras): one job at a time.
  void rightLoop();
  std::thread right_thread_;
  std::mutex right_mutex_;
  std::condition_variable right_cv_;
  const cv::Mat* right_image_ = nullptr;
  bool right_job_ = false, right_done_ = false, right_stop_ = false;
  std::exception_ptr right_error_;  ///< what the right camera's detection threw (rethrown by measure)
};

}  // namespace stewart::daemon
