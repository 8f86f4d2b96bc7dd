#include "vision/stereo/stereo_pose.hpp"

#include "vision/targets/tracker.hpp"

#include <cstdio>

namespace stewart::vision {

namespace {

constexpr std::size_t kReasonCapacity = 160;

const BbTee& knownBbTee(const StereoPoseModel& m, const StereoPoseData& d) {
  return m.pose.bb_T_ee.ok ? m.pose.bb_T_ee : d.bb_T_ee;
}

// Eq. 15 online: the pairs in which {bb} and {ee} both register, averaged once there are enough.
void advanceBbTee(const StereoPoseModel& m, StereoPoseData& d) {
  const int frames = m.options.bb_T_ee_frames;
  if (frames <= 0 || knownBbTee(m, d).ok) return;
  const ClusterPose bb = registerCluster(m.pose.bb, d.pose.points, m.pose.registration);
  const ClusterPose ee = registerCluster(m.pose.ee, d.pose.points, m.pose.registration);
  if (bb.ok() && ee.ok()) d.warmup.push_back(d.pose.points);
  if (static_cast<int>(d.warmup.size()) < frames) return;
  d.bb_T_ee = measureBbTee(m.pose.bb, m.pose.ee, d.warmup, m.pose.registration, m.options.bb_T_ee_covariance_frames);
  d.result.bb_T_ee_measured = d.bb_T_ee.ok;
  d.warmup.clear();
}

}  // namespace

targets::DetectorOptions detectorOptionsFor(const TargetLayout& layout, const StereoPoseOptions& options) {
  targets::DetectorOptions o;
  o.bits = layout.bits;
  o.scheme = layout.family == TargetFamily::RingCodeCctDecode ? targets::RingScheme::CctDecode
                                                              : targets::RingScheme::Schneider;
  o.polarity = options.polarity;
  if (options.threshold_offset > 0) o.threshold_offset = options.threshold_offset;
  if (options.min_dot_diameter_px > 0) o.min_dot_diameter_px = options.min_dot_diameter_px;
  return o;
}

StereoPoseModel makeStereoPoseModel(const StereoRig& rig, const TargetLayout& layout, const StereoPoseOptions& options) {
  StereoPoseModel m;
  m.options = options;
  m.pose = nominalPoseModel(rig, layout, options.bb_T_ee_path ? loadBbTee(*options.bb_T_ee_path) : BbTee{});
  m.pose.reference_window = options.reference_window;
  m.detector = detectorOptionsFor(layout, options);
  return m;
}

StereoPoseData::StereoPoseData(const StereoPoseModel& m) {
  for (Camera& c : camera) {
    if (m.options.tracking_redetect_every > 0) {
      targets::TrackerOptions t;
      t.detector = m.detector;
      t.redetect_every = m.options.tracking_redetect_every;
      t.redetect_on_loss = true;
      c.tracker = std::make_unique<targets::TargetTracker>(t);
    } else {
      c.detector = std::make_unique<targets::RingTargetDetector>(m.detector);
    }
  }
  if (m.options.bb_T_ee_frames > 0) warmup.reserve(static_cast<std::size_t>(m.options.bb_T_ee_frames));
  result.reason.reserve(kReasonCapacity);
  result.target_ids.reserve(64);
}

StereoPoseData::~StereoPoseData() = default;

bool checkImages(const StereoPoseModel& m, StereoPoseData& d, const cv::Mat& left, const cv::Mat& right) {
  StereoPoseResult& r = d.result;
  r.measurement = PoseMeasurement{};
  r.reason.clear();
  for (Detections& x : r.detections) x.clear();
  r.counts = {};
  r.target_ids.clear();
  r.bb_T_ee_measured = false;
  const CameraIntrinsics &L = m.pose.rig.left, &R = m.pose.rig.right;
  if (left.type() == CV_8UC1 && right.type() == CV_8UC1 && left.cols == L.width && left.rows == L.height &&
      right.cols == R.width && right.rows == R.height)
    return true;
  r.measurement.status = PoseStatus::InvalidImages;
  r.reason.assign(toString(PoseStatus::InvalidImages));
  return false;
}

void detectCamera(const StereoPoseModel&, StereoPoseData& d, int camera, const cv::Mat& image) {
  StereoPoseData::Camera& c = d.camera[static_cast<std::size_t>(camera)];
  Detections& out = d.result.detections[static_cast<std::size_t>(camera)];
  DetectionCounts& counts = d.result.counts[static_cast<std::size_t>(camera)];
  counts = DetectionCounts{};
  if (c.tracker) {
    const targets::TrackerCounters before = c.tracker->counters();
    out = c.tracker->update(image);
    const targets::TrackerCounters& after = c.tracker->counters();
    counts.full_detections = static_cast<int>(after.full_detections - before.full_detections);
    counts.tracked = static_cast<int>(after.tracked - before.tracked);
    counts.track_lost = static_cast<int>((after.lost - after.recovered) - (before.lost - before.recovered));
    return;
  }
  out = c.detector->detect(image);
  const targets::RejectCounts& r = c.detector->rejects();
  counts.full_detections = 1;
  counts.geometry = r.geometry;
  counts.overlap = r.overlap;
  counts.duplicate_id = r.duplicate_id;
}

const StereoPoseResult& measureDetected(const StereoPoseModel& m, StereoPoseData& d) {
  StereoPoseResult& r = d.result;
  r.reason.clear();
  r.target_ids.clear();
  r.bb_T_ee_measured = false;
  const BbTee& bb_T_ee = knownBbTee(m, d);
  // While bb_T_ee is being averaged online there is no pose (NoBbTee): every pose of a session goes through
  // the one chain via {ee} (Eq. 16), none through {bb} with another frame error; without online averaging
  // (bb_T_ee_frames 0) and without a file, the direct chain through {bb}.
  const bool warming_up = !bb_T_ee.ok && m.options.bb_T_ee_frames > 0;
  const auto chain = bb_T_ee.ok || warming_up ? PoseMeasurementModel::Chain::ViaEe : PoseMeasurementModel::Chain::Direct;
  r.measurement = measurePose(m.pose, bb_T_ee, chain, d.pose, r.detections[0], r.detections[1]);
  for (const TriangulatedPoint& p : d.pose.points)
    if (p.ok()) r.target_ids.push_back(p.id);
  advanceBbTee(m, d);
  char buf[kReasonCapacity];
  if (warming_up) {
    r.measurement.status = PoseStatus::NoBbTee;
    std::snprintf(buf, sizeof buf, "bb_T_ee (Eq. 15) being measured: %d of %d pairs seeing {bb} and {ee}%s",
                  d.bb_T_ee.ok ? d.bb_T_ee.frames : static_cast<int>(d.warmup.size()), m.options.bb_T_ee_frames,
                  d.bb_T_ee.ok ? ", done: poses from the next pair" : "; no pose until then");
    r.reason.assign(buf);
  } else if (!r.ok()) {
    std::snprintf(buf, sizeof buf, "%s (%d/%d left/right detections, %d triangulated)",
                  toString(r.measurement.status), static_cast<int>(r.detections[0].size()),
                  static_cast<int>(r.detections[1].size()), static_cast<int>(r.target_ids.size()));
    r.reason.assign(buf);
  }
  return r;
}

const StereoPoseResult& measureStereoPose(const StereoPoseModel& m, StereoPoseData& d, const cv::Mat& left,
                                          const cv::Mat& right) {
  if (!checkImages(m, d, left, right)) return d.result;
  detectCamera(m, d, 0, left);
  detectCamera(m, d, 1, right);
  return measureDetected(m, d);
}

const StereoPoseResult& measureStereoPose(const StereoPoseModel& m, StereoPoseData& d, const Detections& left,
                                          const Detections& right) {
  d.result.detections[0] = left;
  d.result.detections[1] = right;
  d.result.counts = {};
  return measureDetected(m, d);
}

bool haveBbTee(const StereoPoseModel& m, const StereoPoseData& d) { return knownBbTee(m, d).ok; }

bool dependsOnEarlierPairs(const StereoPoseModel& m, const StereoPoseData& d) {
  return (m.options.bb_T_ee_frames > 0 && !haveBbTee(m, d)) || m.options.reference_window > 1 ||
         m.options.tracking_redetect_every > 0;
}

}  // namespace stewart::vision
