#include "daemon/frame_assembler.hpp"

#include "daemon/message_decode.hpp"

#include <bot_core/images_t.hpp>

#include <cstdlib>
#include <utility>

namespace stewart::daemon {

FrameAssembler::FrameAssembler(const DaemonConfig& cfg) : cfg_(cfg) {
  for (auto& h : half_) {
    h.create(cfg.height, cfg.width, CV_8UC1);
    h.setTo(0);
  }
  scratch_.decoded.create(cfg.height, cfg.width, CV_8UC1);
  detail_.reserve(256);
  if (cfg.input_mode == InputMode::Detections) {
    const DetectorSettings ours = detectorSettings(cfg);
    expected_ = {ours.digest, ours.text, cfg.width, cfg.height};
  }
}

Reason FrameAssembler::images(const void* data, std::size_t size, cv::Mat& left, cv::Mat& right,
                              std::int64_t& utime, bool borrow) {
  const Reason r = parseImagesMessage(data, size, images_view_);
  if (r != Reason::None && r != Reason::ImageMissingLeftRight) {
    detail_ = "message of " + std::to_string(size) + " bytes is not a valid bot_core.images_t";
    return r;
  }
  const ImagesView& m = images_view_;
  int li = -1, ri = -1, nl = 0, nr = 0;
  for (int i = 0; r == Reason::None && i < m.n_images; ++i) {
    if (m.image_types[static_cast<std::size_t>(i)] == bot_core::images_t::LEFT) { li = i; ++nl; }
    if (m.image_types[static_cast<std::size_t>(i)] == bot_core::images_t::RIGHT) { ri = i; ++nr; }
  }
  if (nl != 1 || nr != 1) {
    detail_ = "images_t with " + std::to_string(nl) + " LEFT and " + std::to_string(nr) +
              " RIGHT images (need one of each)";
    return Reason::ImageMissingLeftRight;
  }
  ImageDecodeResult d =
      decodeToGrey(m.images[static_cast<std::size_t>(li)], cfg_.width, cfg_.height, left, scratch_, borrow);
  if (d.ok()) d = decodeToGrey(m.images[static_cast<std::size_t>(ri)], cfg_.width, cfg_.height, right, scratch_, borrow);
  if (!d.ok()) {
    detail_ = d.detail;
    return d.reason;
  }
  utime = m.utime;
  exposure_ = {m.images[static_cast<std::size_t>(li)].utime, m.images[static_cast<std::size_t>(ri)].utime};
  return Reason::None;
}

HalfResult FrameAssembler::half(int camera, const void* data, std::size_t size, std::int64_t received_us) {
  HalfResult res;
  const std::string& ch = camera == 0 ? cfg_.channels.left : cfg_.channels.right;
  const Reason r = parseImageMessage(data, size, half_view_);
  if (r != Reason::None) {
    detail_ = ch + ": message of " + std::to_string(size) + " bytes is not a valid bot_core.image_t";
    res.refused = r;
    return res;
  }
  const auto c = static_cast<std::size_t>(camera), o = static_cast<std::size_t>(1 - camera);
  if (half_valid_[c]) {  // the previous half of this camera never found its partner
    half_valid_[c] = false;
    ++res.unpaired;
    res.unpaired_detail = ch + ": image at utime " + std::to_string(half_utime_[c]) +
                          " had no partner within the pair tolerance";
  }
  const ImageDecodeResult d = decodeToGrey(half_view_, cfg_.width, cfg_.height, half_[c], scratch_);
  if (!d.ok()) {
    detail_ = ch + ": " + d.detail;
    res.refused = d.reason;
    return res;
  }
  half_utime_[c] = half_view_.utime;
  half_received_[c] = received_us;
  half_valid_[c] = true;
  if (!half_valid_[o]) return res;
  const std::int64_t dt = half_utime_[c] - half_utime_[o];
  if (std::abs(dt) > cfg_.pair_tolerance_us) {
    // Keep the newer half, give up the older one.
    const std::size_t older = dt > 0 ? o : c;
    half_valid_[older] = false;
    ++res.unpaired;
    res.unpaired_detail = std::string(older == 0 ? cfg_.channels.left : cfg_.channels.right) + ": image at utime " +
                          std::to_string(half_utime_[older]) + " is " + std::to_string(std::abs(dt)) +
                          " µs from its partner (tolerance " + std::to_string(cfg_.pair_tolerance_us) + " µs)";
    return res;
  }
  res.complete = true;
  return res;
}

void FrameAssembler::takePair(cv::Mat& left, cv::Mat& right, std::int64_t& utime, std::int64_t& received_us) {
  std::swap(left, half_[0]);  // exchange buffers: no copy, no allocation
  std::swap(right, half_[1]);
  utime = half_utime_[0];
  exposure_ = half_utime_;
  received_us = std::min(half_received_[0], half_received_[1]);
  half_valid_ = {false, false};
}

Reason FrameAssembler::detections(const void* data, std::size_t size, std::array<vision::Detections, 2>& out,
                                  std::array<DetectionCounts, 2>& counts, std::int64_t& utime) {
  const Reason r = decodeInto(detections_msg_, data, size, Reason::DetectionsBadFingerprint, Reason::DetectionsTruncated);
  if (r != Reason::None) {
    detail_ = cfg_.channels.detections + ": message of " + std::to_string(size) +
              " bytes is not a valid stewart.stereo_detections_t";
    return r;
  }
  const Reason v = readStereoDetections(detections_msg_, expected_, out, counts, exposure_, detail_);
  if (v != Reason::None) {
    detail_ = cfg_.channels.detections + ": " + detail_;
    return v;
  }
  utime = detections_msg_.utime;
  return Reason::None;
}

Reason FrameAssembler::legs(const void* data, std::size_t size, LegSample& out) {
  const Reason r = decodeInto(legs_msg_, data, size, Reason::LegBadFingerprint, Reason::LegTruncated);
  if (r != Reason::None) {
    detail_ = cfg_.channels.legs + ": message of " + std::to_string(size) +
              " bytes is not a valid stewart.leg_readings_t";
    return r;
  }
  out.utime = legs_msg_.utime;
  out.seq = legs_msg_.seq;
  for (int i = 0; i < kLegs; ++i) out.q(i) = legs_msg_.q_mm[i];
  out.controller_state = legs_msg_.controller_state;
  return Reason::None;
}

void fillFrameRecord(const Measurement& m, const LegLookup& legs, std::int64_t utime, std::int64_t seq,
                     FrameRecord& r) {
  r.utime = utime;
  r.seq = seq;
  r.dropped = false;
  r.valid = m.status == MeasureStatus::Ok;
  r.pose = m.pose;
  r.covariance = m.covariance;
  r.legs_status = legs.status;
  r.q = legs.q;
  r.reason.assign(m.reason);
}

}  // namespace stewart::daemon
