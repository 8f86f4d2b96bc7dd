#include "daemon/detections_wire.hpp"

#include "common/fnv1a.hpp"
#include "vision/stereo/stereo_pose.hpp"
#include "vision/stereo/target_layout.hpp"

#include <cmath>
#include <cstdio>

namespace stewart::daemon {

namespace {

void put(std::string& s, const char* key, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%s%s=%.17g", s.empty() ? "" : " ", key, v);
  s += buf;
}

void put(std::string& s, const char* key, const char* v) {
  s += std::string(s.empty() ? "" : " ") + key + "=" + v;
}

DetectorSettings settingsOf(std::string text) {
  DetectorSettings d;
  d.digest = "fnv1a64:" + fnv1a64Hex(text);
  d.text = std::move(text);
  return d;
}

bool finite(const Eigen::Vector2d& v) { return std::isfinite(v.x()) && std::isfinite(v.y()); }
bool finite(const Eigen::Matrix2d& m) { return m.allFinite(); }

}  // namespace

DetectorSettings detectorSettings(const vision::StereoPoseModel& model) {
  const vision::targets::DetectorOptions& o = model.detector;
  std::string s;
  put(s, "bits", o.bits);
  put(s, "scheme", vision::targets::toString(o.scheme));
  put(s, "polarity", vision::targets::toString(o.polarity));
  put(s, "decode", o.decode);
  put(s, "min_dot_diameter_px", o.min_dot_diameter_px);
  put(s, "max_dot_diameter_px", o.max_dot_diameter_px);
  put(s, "max_axis_ratio", o.max_axis_ratio);
  put(s, "min_contrast", o.min_contrast);
  put(s, "threshold_offset", o.threshold_offset);
  put(s, "decimation", o.decimation);
  put(s, "min_code_margin", o.min_code_margin);
  put(s, "max_edge_rms_px", o.max_edge_rms_px);
  put(s, "min_quality", o.min_quality);
  put(s, "correct_perspective", o.correct_perspective);
  put(s, "intensity_fit", o.intensity_fit);
  put(s, "edge_rays", o.edge_rays);
  put(s, "tracking_redetect_every", model.options.tracking_redetect_every);
  return settingsOf(std::move(s));
}

DetectorSettings detectorSettings(const DaemonConfig& cfg) {
  if (cfg.measurement.stage != "coded_targets") return settingsOf("stage=" + cfg.measurement.stage);
  vision::StereoPoseModel m;  // the detector's part only: no rig, no bb_T_ee file is read
  m.options = cfg.measurement.coded_targets.pose;
  m.detector = vision::detectorOptionsFor(vision::loadTargetLayout(*cfg.target_layout_path), m.options);
  return detectorSettings(m);
}

std::array<std::string, 2> cameraSources(const DaemonConfig& cfg) {
  if (cfg.image_layout == InputMode::ImagePair) return {cfg.channels.left, cfg.channels.right};
  return {cfg.channels.stereo + ":LEFT", cfg.channels.stereo + ":RIGHT"};
}

void fillStereoDetections(const Measurement& m, std::int64_t utime, std::int64_t seq,
                          const std::array<std::int64_t, 2>& exposure_utime, const std::array<std::string, 2>& sources,
                          int width, int height, const char* stage, const std::string& digest,
                          stewart::stereo_detections_t& d) {
  d.utime = utime;
  d.seq = seq;
  d.detector = stage;
  d.settings_digest = digest;
  for (std::size_t c = 0; c < 2; ++c) {
    stewart::camera_detections_t& o = d.cameras[c];
    const vision::Detections& src = m.detections[c];
    const DetectionCounts& k = m.camera_counts[c];
    o.camera = static_cast<std::int8_t>(c);
    o.source = sources[c];
    o.exposure_utime = exposure_utime[c];
    o.width = width;
    o.height = height;
    o.withheld_geometry = k.geometry;
    o.withheld_overlap = k.overlap;
    o.withheld_duplicate_id = k.duplicate_id;
    o.track_lost = k.track_lost;
    o.full_detections = k.full_detections;
    o.tracked = k.tracked;
    const std::size_t n = src.size();
    o.n = static_cast<std::int32_t>(n);
    o.id.resize(n);
    o.code.resize(n);
    o.family.resize(n);
    o.centre_px.resize(n);
    o.covariance_px2.resize(n);
    o.quality.resize(n);
    o.ellipse_px.resize(n);
    o.has_ellipse.resize(n);
    o.ellipse_centre_px.resize(n);
    o.ellipse_covariance_px2.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const vision::TargetDetection& t = src[i];
      o.id[i] = t.id;
      o.code[i] = static_cast<std::int32_t>(t.code);
      o.family[i] = static_cast<std::int8_t>(t.family);
      o.centre_px[i] = {t.centre.x(), t.centre.y()};
      o.covariance_px2[i] = {t.covariance(0, 0), t.covariance(0, 1), t.covariance(1, 0), t.covariance(1, 1)};
      o.quality[i] = t.quality;
      o.ellipse_px[i] = {t.semi_major, t.semi_minor, t.angle};
      o.has_ellipse[i] = t.has_ellipse;
      o.ellipse_centre_px[i] = {t.ellipse_centre.x(), t.ellipse_centre.y()};
      const Eigen::Matrix2d& e = t.ellipse_covariance;
      o.ellipse_covariance_px2[i] = {e(0, 0), e(0, 1), e(1, 0), e(1, 1)};
    }
  }
}

Reason readStereoDetections(const stewart::stereo_detections_t& msg, const DetectionsExpected& expected,
                            std::array<vision::Detections, 2>& out, std::array<DetectionCounts, 2>& counts,
                            std::array<std::int64_t, 2>& exposure_utime, std::string& detail) {
  if (msg.settings_digest != expected.digest) {
    detail = "pair at utime " + std::to_string(msg.utime) + " was detected with other detector settings (digest " +
             msg.settings_digest + ", ours " + expected.digest + ": " + expected.settings_text +
             ") — give the detect role the same measurement.coded_targets and target_layout as this daemon";
    return Reason::DetectionsSettingsMismatch;
  }
  for (std::size_t c = 0; c < 2; ++c) {
    const stewart::camera_detections_t& in = msg.cameras[c];
    const char* which = c == 0 ? "LEFT" : "RIGHT";
    if (in.camera != static_cast<std::int8_t>(c)) {
      detail = std::string("cameras[") + std::to_string(c) + "] is camera " + std::to_string(in.camera) +
               " (must be " + which + ")";
      return Reason::DetectionsInvalid;
    }
    if (in.width != expected.width || in.height != expected.height) {
      detail = std::string(which) + " (" + in.source + "): image of " + std::to_string(in.width) + "x" +
               std::to_string(in.height) + " px, the calibration's is " + std::to_string(expected.width) + "x" +
               std::to_string(expected.height) + " — check input.width_px/height_px on both hosts";
      return Reason::DetectionsCalibrationMismatch;
    }
    if (in.n < 0 || in.n > kMaxTargets) {
      detail = std::string(which) + ": " + std::to_string(in.n) + " targets (at most " + std::to_string(kMaxTargets) + ")";
      return Reason::DetectionsInvalid;
    }
    vision::Detections& d = out[c];
    d.resize(static_cast<std::size_t>(in.n));
    for (std::size_t i = 0; i < d.size(); ++i) {
      vision::TargetDetection& t = d[i];
      t.id = in.id[i];
      t.code = static_cast<std::uint32_t>(in.code[i]);
      if (in.family[i] < 0 || in.family[i] > static_cast<std::int8_t>(vision::TargetFamily::PlainDot)) {
        detail = std::string(which) + ": detection " + std::to_string(i) + " of unknown family " +
                 std::to_string(in.family[i]);
        return Reason::DetectionsInvalid;
      }
      t.family = static_cast<vision::TargetFamily>(in.family[i]);
      t.centre = {in.centre_px[i][0], in.centre_px[i][1]};
      const auto& v = in.covariance_px2[i];
      t.covariance << v[0], v[1], v[2], v[3];
      t.quality = in.quality[i];
      t.semi_major = in.ellipse_px[i][0];
      t.semi_minor = in.ellipse_px[i][1];
      t.angle = in.ellipse_px[i][2];
      t.has_ellipse = in.has_ellipse[i];
      t.ellipse_centre = {in.ellipse_centre_px[i][0], in.ellipse_centre_px[i][1]};
      const auto& e = in.ellipse_covariance_px2[i];
      t.ellipse_covariance << e[0], e[1], e[2], e[3];
      if (!finite(t.centre) || !finite(t.covariance) || !finite(t.ellipse_centre) || !finite(t.ellipse_covariance) ||
          !std::isfinite(t.quality) || !std::isfinite(t.semi_major) || !std::isfinite(t.semi_minor) ||
          !std::isfinite(t.angle)) {
        detail = std::string(which) + ": detection " + std::to_string(i) + " (id " + std::to_string(t.id) +
                 ") has a non-finite value";
        return Reason::DetectionsInvalid;
      }
    }
    DetectionCounts& k = counts[c];
    k.geometry = in.withheld_geometry;
    k.overlap = in.withheld_overlap;
    k.duplicate_id = in.withheld_duplicate_id;
    k.track_lost = in.track_lost;
    k.full_detections = in.full_detections;
    k.tracked = in.tracked;
    exposure_utime[c] = in.exposure_utime;
  }
  return Reason::None;
}

}  // namespace stewart::daemon
