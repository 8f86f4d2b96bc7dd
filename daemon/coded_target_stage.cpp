#include "daemon/coded_target_stage.hpp"

#include "common/atomic_file.hpp"

#include <spdlog/spdlog.h>

#include <exception>
#include <utility>

namespace stewart::daemon {

namespace {

MeasureStatus measureStatusOf(vision::PoseStatus s) {
  switch (s) {
    case vision::PoseStatus::Ok: return MeasureStatus::Ok;
    case vision::PoseStatus::NoPlatform:
    case vision::PoseStatus::NoReference: return MeasureStatus::TooFewTargets;
    case vision::PoseStatus::InvalidImages: return MeasureStatus::InvalidInput;
    case vision::PoseStatus::NoBbTee:
    case vision::PoseStatus::GimbalLock: return MeasureStatus::PoseFailed;
  }
  return MeasureStatus::PoseFailed;
}

}  // namespace

CodedTargetStage::CodedTargetStage(std::shared_ptr<const vision::StereoPoseModel> model, bool parallel_cameras,
                                   std::optional<std::string> bb_T_ee_save_path)
    : model_(std::move(model)), data_(*model_), bb_T_ee_save_path_(std::move(bb_T_ee_save_path)) {
  if (parallel_cameras) right_thread_ = std::thread([this] { rightLoop(); });
}

CodedTargetStage::~CodedTargetStage() {
  if (!right_thread_.joinable()) return;
  {
    std::lock_guard<std::mutex> lock(right_mutex_);
    right_stop_ = true;
  }
  right_cv_.notify_all();
  right_thread_.join();
}

void CodedTargetStage::rightLoop() {
  std::unique_lock<std::mutex> lock(right_mutex_);
  for (;;) {
    right_cv_.wait(lock, [&] { return right_job_ || right_stop_; });
    if (right_stop_) return;
    lock.unlock();
    std::exception_ptr error;
    try {  // never std::terminate on this thread: the failure goes to the worker (measure rethrows it)
      vision::detectCamera(*model_, data_, 1, *right_image_);
    } catch (...) {
      error = std::current_exception();
    }
    lock.lock();
    right_error_ = error;
    right_job_ = false;
    right_done_ = true;
    right_cv_.notify_all();
  }
}

// Both cameras at once: the pair takes as long as the slower image (each camera has its own
// detector and result slot in the unit's workspace).
void CodedTargetStage::detectBoth(const cv::Mat& left, const cv::Mat& right) {
  {
    std::lock_guard<std::mutex> lock(right_mutex_);
    right_image_ = &right;
    right_done_ = false;
    right_job_ = true;
  }
  right_cv_.notify_all();
  vision::detectCamera(*model_, data_, 0, left);
  std::unique_lock<std::mutex> lock(right_mutex_);
  right_cv_.wait(lock, [&] { return right_done_; });
  if (right_error_) std::rethrow_exception(std::exchange(right_error_, nullptr));
}

// Once per stage, when the unit completed the online bb_T_ee (Eq. 15).
void CodedTargetStage::keepBbTee() const {
  if (!bb_T_ee_save_path_) return;
  const std::string err = writeFileAtomically(*bb_T_ee_save_path_, vision::bbTeeToYaml(data_.bb_T_ee));
  if (!err.empty())
    spdlog::error("bb_T_ee measured but not kept for --resume: {} — a restarted daemon would have to see "
                  "{{bb}} and {{ee}} together again", err);
}

void CodedTargetStage::measure(const StereoInput& in, Measurement& out) {
  out.n_targets = 0;
  out.rms_residual_mm = 0;
  out.reason.clear();
  out.counts = DetectionCounts{};
  out.camera_counts = {};
  for (auto& d : out.detections) d.clear();
  const vision::StereoPoseResult* r = &data_.result;
  if (in.detections) {  // input.mode detections: the detect role's targets, the same pose chain
    r = &vision::measureStereoPose(*model_, data_, (*in.detections)[0], (*in.detections)[1]);
    if (in.detection_counts) data_.result.counts = *in.detection_counts;
  } else if (!in.left || !in.right) {
    out.status = MeasureStatus::InvalidInput;
    out.reason.assign(vision::toString(vision::PoseStatus::InvalidImages));
    return;
  } else if (vision::checkImages(*model_, data_, *in.left, *in.right)) {  // else InvalidImages with its reason
    if (right_thread_.joinable()) {
      detectBoth(*in.left, *in.right);
    } else {
      vision::detectCamera(*model_, data_, 0, *in.left);
      vision::detectCamera(*model_, data_, 1, *in.right);
    }
    if (!in.detect_only) r = &vision::measureDetected(*model_, data_);
  }
  if (r->bb_T_ee_measured) keepBbTee();

  for (std::size_t k = 0; k < 2; ++k) {
    out.detections[k] = r->detections[k];
    out.camera_counts[k] = r->counts[k];
    out.counts += r->counts[k];
  }
  if (in.detect_only) {  // the detect role: detections only (an image of the wrong size says so)
    const bool images_ok = r->measurement.status != vision::PoseStatus::InvalidImages;
    out.status = images_ok ? MeasureStatus::Ok : MeasureStatus::InvalidInput;
    out.reason.assign(images_ok ? "" : r->reason);
    return;
  }
  out.status = measureStatusOf(r->measurement.status);
  out.reason.assign(r->reason);
  for (const int id : r->target_ids)
    if (out.n_targets < kMaxTargets) out.target_ids[static_cast<std::size_t>(out.n_targets++)] = id;
  if (!r->ok()) return;
  out.pose = r->measurement.pose;
  out.quaternion = Eigen::Quaterniond(r->measurement.B_T_A.linear());
  out.covariance = r->measurement.covariance;
  out.rms_residual_mm = r->measurement.aa.rms_mm;
}

}  // namespace stewart::daemon
