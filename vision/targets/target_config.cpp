#include "vision/targets/target_config.hpp"

namespace stewart::vision::targets {
namespace {

bool boolean(const yaml::Ctx& c) {
  if (!c.node.IsScalar()) c.fail("expected true or false");
  try {
    return c.node.as<bool>();
  } catch (const YAML::Exception&) {
    c.fail("expected true or false, got '" + c.node.Scalar() + "'");
  }
}

int integer(const yaml::Ctx& c, int lo, int hi) {
  const double v = c.number();
  if (v != static_cast<int>(v) || v < lo || v > hi)
    c.fail("expected a whole number in " + std::to_string(lo) + " … " + std::to_string(hi) + ", got '" +
           c.node.Scalar() + "'");
  return static_cast<int>(v);
}

double positive(const yaml::Ctx& c) {
  const double v = c.number();
  if (!(v > 0)) c.fail("must be positive, got '" + c.node.Scalar() + "'");
  return v;
}

}  // namespace

TrackerOptions TargetConfig::trackerOptions() const {
  TrackerOptions t;
  t.detector = ring;
  t.redetect_every = redetect_every;
  return t;
}

TargetConfig loadTargetConfig(const yaml::Ctx& n) {
  TargetConfig c;
  if (n.node.IsNull() || !n.node.IsDefined()) return c;
  if (!n.node.IsMap()) n.fail("expected a mapping (family, scheme, bits, …)");
  bool ring = true;
  if (n.has("family")) {
    const yaml::Ctx f = n.child("family");
    const std::string s = f.string();
    if (s == "ring") ring = true;
    else if (s == "apriltag36h11") ring = false;
    else f.fail("unknown family '" + s + "'; use ring or apriltag36h11");
  }
  if (n.has("scheme")) {
    const yaml::Ctx f = n.child("scheme");
    const auto s = parseRingScheme(f.string());
    if (!s) f.fail("unknown scheme '" + f.string() + "'; use schneider or cctdecode");
    c.ring.scheme = *s;
  }
  c.family = ring ? familyOf(c.ring.scheme) : TargetFamily::AprilTag36h11;
  if (n.has("bits")) {
    const yaml::Ctx f = n.child("bits");
    c.ring.bits = integer(f, 8, 16);
    if (!isSupportedBits(c.ring.bits)) f.fail("unsupported N = " + f.node.Scalar() + "; use 8, 10, 12, 14 or 16");
  }
  if (n.has("polarity")) {
    const yaml::Ctx f = n.child("polarity");
    const auto p = parsePolarity(f.string());
    if (!p) f.fail("unknown polarity '" + f.string() + "'; use auto, light or dark");
    c.ring.polarity = *p;
  }
  if (n.has("min_dot_diameter_px")) c.ring.min_dot_diameter_px = positive(n.child("min_dot_diameter_px"));
  if (n.has("max_dot_diameter_px")) c.ring.max_dot_diameter_px = positive(n.child("max_dot_diameter_px"));
  if (c.ring.max_dot_diameter_px < c.ring.min_dot_diameter_px)
    n.child("max_dot_diameter_px").fail("must not be smaller than min_dot_diameter_px");
  if (n.has("min_contrast")) c.ring.min_contrast = positive(n.child("min_contrast"));
  if (n.has("correct_perspective")) c.ring.correct_perspective = boolean(n.child("correct_perspective"));
  if (n.has("redetect_every")) c.redetect_every = integer(n.child("redetect_every"), 1, 1000000);
  if (n.has("apriltag")) {
    const yaml::Ctx a = n.child("apriltag");
    if (a.has("quad_decimate")) c.apriltag.quad_decimate = static_cast<float>(positive(a.child("quad_decimate")));
    if (a.has("threads")) c.apriltag.threads = integer(a.child("threads"), 1, 64);
  }
  yaml::warnKeys(n);  // the section's own unknown and duplicate keys (file:line)
  return c;
}

FamilyDetector::FamilyDetector(const TargetConfig& config) : config_(config) {
  if (config_.family == TargetFamily::AprilTag36h11)
    apriltag_ = std::make_unique<AprilTagDetector>(config_.apriltag);
  else
    ring_ = std::make_unique<RingTargetDetector>(config_.ring);
}

const Detections& FamilyDetector::detect(const cv::Mat& grey) {
  return apriltag_ ? apriltag_->detect(grey) : ring_->detect(grey);
}

}  // namespace stewart::vision::targets
