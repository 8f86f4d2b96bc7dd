#include "daemon/coded_target_stage.hpp"

#include "common/atomic_file.hpp"

#include <spdlog/spdlog.h>

#include <cstdio>
#include <exception>
#include <utility>

namespace stewart::daemon {

namespace {

vision::targets::DetectorOptions detectorOptions(const vision::TargetLayout& layout,
                                                 const CodedTargetStageConfig& cfg) {
  vision::targets::DetectorOptions o;
  o.bits = layout.bits;
  o.scheme = layout.family == vision::TargetFamily::RingCodeCctDecode ? vision::targets::RingScheme::CctDecode
                                                                       : vision::targets::RingScheme::Schneider;
  o.polarity = cfg.polarity;
  if (cfg.threshold_offset > 0) o.threshold_offset = cfg.threshold_offset;
  if (cfg.min_dot_diameter_px > 0) o.min_dot_diameter_px = cfg.min_dot_diameter_px;
  return o;
}

template <typename... A>
void setReason(std::string& r, const char* fmt, A... a) {
  char buf[160];
  std::snprintf(buf, sizeof buf, fmt, a...);
  r.assign(buf);
}

}  // namespace

CodedTargetStage::CodedTargetStage(const vision::StereoRig& rig, const vision::TargetLayout& layout,
                                   const CodedTargetStageConfig& cfg)
    : left_(detectorOptions(layout, cfg)), right_(detectorOptions(layout, cfg)), cfg_(cfg) {
  model_.rig = rig;
  model_.layout = layout;
  model_.bb = vision::nominalSurvey(layout.bb);
  model_.aa = vision::nominalSurvey(layout.aa);
  model_.ee = vision::nominalSurvey(layout.ee);
  model_.reference_window = cfg.reference_window;
  if (cfg.bb_T_ee_path) model_.bb_T_ee = vision::loadBbTee(*cfg.bb_T_ee_path);  // ConfigError at start-up
  model_.chain = model_.bb_T_ee.ok ? vision::PoseMeasurementModel::Chain::ViaEe
                                   : vision::PoseMeasurementModel::Chain::Direct;
  if (cfg.tracking_redetect_every > 0) {
    vision::targets::TrackerOptions t;
    t.detector = detectorOptions(layout, cfg);
    t.redetect_every = cfg.tracking_redetect_every;
    t.redetect_on_loss = true;
    left_track_ = std::make_unique<vision::targets::TargetTracker>(t);
    right_track_ = std::make_unique<vision::targets::TargetTracker>(t);
  }
  warmup_.reserve(static_cast<std::size_t>(cfg.bb_T_ee_frames));
  if (cfg.parallel_cameras) right_thread_ = std::thread([this] { rightLoop(); });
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
      right_counts_ = DetectionCounts{};
      detect(1, *right_image_, *right_out_, right_counts_);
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

void CodedTargetStage::detect(int camera, const cv::Mat& image, vision::Detections& out, DetectionCounts& counts) {
  if (vision::targets::TargetTracker* t = (camera == 0 ? left_track_ : right_track_).get()) {
    const vision::targets::TrackerCounters before = t->counters();
    out = t->update(image);
    const vision::targets::TrackerCounters& after = t->counters();
    counts.full_detections += static_cast<int>(after.full_detections - before.full_detections);
    counts.tracked += static_cast<int>(after.tracked - before.tracked);
    counts.track_lost += static_cast<int>((after.lost - after.recovered) - (before.lost - before.recovered));
    return;
  }
  vision::targets::RingTargetDetector& d = camera == 0 ? left_ : right_;
  out = d.detect(image);
  const vision::targets::RejectCounts& r = d.rejects();
  counts.full_detections += 1;
  counts.geometry += r.geometry;
  counts.overlap += r.overlap;
  counts.duplicate_id += r.duplicate_id;
}

void CodedTargetStage::measure(const StereoInput& in, Measurement& out) {
  out.n_targets = 0;
  out.rms_residual_mm = 0;
  out.reason.clear();
  out.counts = DetectionCounts{};
  for (auto& d : out.detections) d.clear();
  if (!in.left || !in.right || in.left->type() != CV_8UC1 || in.right->type() != CV_8UC1 ||
      in.left->cols != model_.rig.left.width || in.left->rows != model_.rig.left.height ||
      in.right->cols != model_.rig.right.width || in.right->rows != model_.rig.right.height) {
    out.status = MeasureStatus::InvalidInput;
    out.reason.assign("images are not two 8-bit grey images of the calibrated size");
    return;
  }
  if (right_thread_.joinable()) {  // both cameras at once: the pair takes as long as the slower image
    {
      std::lock_guard<std::mutex> lock(right_mutex_);
      right_image_ = in.right;
      right_out_ = &out.detections[1];
      right_done_ = false;
      right_job_ = true;
    }
    right_cv_.notify_all();
    detect(0, *in.left, out.detections[0], out.counts);
    std::unique_lock<std::mutex> lock(right_mutex_);
    right_cv_.wait(lock, [&] { return right_done_; });
    if (right_error_) std::rethrow_exception(std::exchange(right_error_, nullptr));
    out.counts += right_counts_;
  } else {
    detect(0, *in.left, out.detections[0], out.counts);
    detect(1, *in.right, out.detections[1], out.counts);
  }
  const vision::PoseMeasurement m = vision::measurePose(model_, data_, out.detections[0], out.detections[1]);
  for (const auto& p : data_.points)
    if (p.ok() && out.n_targets < kMaxTargets) out.target_ids[static_cast<std::size_t>(out.n_targets++)] = p.id;

  // bb_T_ee once (Eq. 15): from the first frames that see both {bb} and {ee}.
  if (!model_.bb_T_ee.ok) {
    const vision::ClusterPose bb = vision::registerCluster(model_.bb, data_.points, model_.registration);
    const vision::ClusterPose ee = vision::registerCluster(model_.ee, data_.points, model_.registration);
    if (bb.ok() && ee.ok()) warmup_.push_back(data_.points);
    if (static_cast<int>(warmup_.size()) >= cfg_.bb_T_ee_frames) {
      model_.bb_T_ee = vision::measureBbTee(model_.bb, model_.ee, warmup_, model_.registration);
      if (model_.bb_T_ee.ok) {
        model_.chain = vision::PoseMeasurementModel::Chain::ViaEe;
        if (cfg_.bb_T_ee_save_path) {  // once per stage, at warm-up
          const std::string err = writeFileAtomically(*cfg_.bb_T_ee_save_path, vision::bbTeeToYaml(model_.bb_T_ee));
          if (!err.empty())
            spdlog::error("bb_T_ee measured but not kept for --resume: {} — a restarted daemon would have to see "
                          "{{bb}} and {{ee}} together again", err);
        }
      }
      warmup_.clear();
    }
  }

  if (!m.ok()) {
    out.status = m.status == vision::PoseStatus::NoPlatform || m.status == vision::PoseStatus::NoReference
                     ? MeasureStatus::TooFewTargets
                     : MeasureStatus::PoseFailed;
    setReason(out.reason, "%s (%d/%d left/right detections, %d triangulated)", vision::toString(m.status),
              static_cast<int>(out.detections[0].size()), static_cast<int>(out.detections[1].size()), out.n_targets);
    return;
  }
  out.status = MeasureStatus::Ok;
  out.pose = m.pose;
  out.quaternion = Eigen::Quaterniond(m.B_T_A.linear());
  out.covariance = m.covariance;
  out.rms_residual_mm = m.aa.rms_mm;
}

}  // namespace stewart::daemon
