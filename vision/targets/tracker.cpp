#include "vision/targets/tracker.hpp"

#include <visp3/core/vpException.h>
#include <visp3/core/vpImagePoint.h>

#include <algorithm>
#include <cmath>

namespace stewart::vision::targets {

namespace {
DetectorOptions withDecode(DetectorOptions o, bool decode) {
  o.decode = decode;
  return o;
}
}  // namespace

struct TargetTracker::Track {
  int id = -1;
  bool coded = true;
  bool alive = false;
  Polarity polarity = Polarity::Light;
  vpDot2 dot;
  std::int64_t stamp = -1;   ///< frame of the last (re)initialisation
  Ellipse ellipse;           ///< last fitted dot ellipse
  TargetDetection detection;
};

TargetTracker::TargetTracker(const TrackerOptions& options)
    : options_(options), detector_(withDecode(options.detector, true)), plain_(withDecode(options.detector, false)) {
  options_.redetect_every = std::max(1, options_.redetect_every);
  tracks_.reserve(64);
  out_.reserve(64);
}

TargetTracker::~TargetTracker() = default;

void TargetTracker::startTrack(const RefineResult& r, int id, bool coded) {
  Track* t = nullptr;
  for (auto& p : tracks_)
    if (p->id == id && p->coded == coded) t = p.get();
  if (!t) {
    tracks_.push_back(std::make_unique<Track>());
    t = tracks_.back().get();
  }
  t->id = id;
  t->coded = coded;
  t->polarity = r.polarity;
  t->ellipse = r.dot;
  t->detection = r.detection;
  t->detection.id = id;
  // vpDot2 follows the pixels on the dot's side of the mid level.
  const double mid = 0.5 * (r.dot_level + r.ground_level);
  const unsigned lo = r.polarity == Polarity::Light ? static_cast<unsigned>(std::clamp(mid, 0.0, 255.0)) : 0u;
  const unsigned hi = r.polarity == Polarity::Light ? 255u : static_cast<unsigned>(std::clamp(mid, 0.0, 255.0));
  t->dot = vpDot2();
  t->dot.setGraphics(false);
  t->dot.setComputeMoments(false);
  t->dot.setEllipsoidShapePrecision(0.0);  // shape checked by our ellipse fit instead
  t->alive = false;
  t->stamp = frame_ - 1;
  try {
    t->dot.initTracking(view_, vpImagePoint(r.dot.centre.y(), r.dot.centre.x()), lo, hi);
    t->alive = true;
  } catch (const vpException&) {
    t->alive = false;
  }
}

void TargetTracker::addDot(int id, const TargetDetection& dot, Polarity polarity) {
  RefineResult r;
  r.ok = true;
  r.polarity = polarity;
  r.dot.centre = dot.centre;
  r.dot.a = dot.semi_major;
  r.dot.b = dot.semi_minor;
  r.dot.theta = dot.angle;
  r.detection = dot;
  // Levels are measured at the first update; until then use the detection's ellipse.
  pending_dots_.push_back({id, r});
}

void TargetTracker::fullDetection(const cv::Mat& grey, std::int64_t now) {
  ++counters_.full_detections;
  const Detections& ds = detector_.detect(grey);
  for (const TargetDetection& d : ds) {
    // Re-fit to get the levels and ellipse for the vpDot2 initialisation.
    Ellipse e;
    e.centre = d.centre;
    e.a = d.semi_major;
    e.b = d.semi_minor;
    e.theta = d.angle;
    for (const Polarity p : {Polarity::Light, Polarity::Dark}) {
      if (detector_.options().polarity != Polarity::Auto && detector_.options().polarity != p) continue;
      RefineResult r = detector_.refine(grey, e, p);
      if (r.ok && r.detection.id == d.id) {
        startTrack(r, d.id, true);
        break;
      }
    }
  }
  if (options_.redetect_on_loss)  // a coded target this detection did not find is no longer followed
    tracks_.erase(std::remove_if(tracks_.begin(), tracks_.end(),
                                 [now](const auto& t) { return t->coded && t->stamp != now; }),
                  tracks_.end());
}

bool TargetTracker::follow(const cv::Mat& grey, Track& t) {
  if (!t.alive) return false;
  try {
    t.dot.track(view_);
  } catch (const vpException&) {
    return false;
  }
  const vpImagePoint cog = t.dot.getCog();
  Ellipse guess = t.ellipse;
  guess.centre = Eigen::Vector2d(cog.get_u(), cog.get_v());
  if (!options_.refine) {
    t.ellipse = guess;
    t.detection.centre = guess.centre;
    t.detection.has_ellipse = false;  // a centre of gravity, not a fitted ellipse
    return true;
  }
  RefineResult r = (t.coded ? detector_ : plain_).refine(grey, guess, t.polarity, true);
  if (!r.ok) {
    if (t.coded) return false;  // a coded target must re-read its ID
    // A plain dot keeps vpDot2's centre of gravity, flagged by quality 0 and a
    // covariance of 1/12 px² (one-pixel quantisation, a conservative bound).
    t.ellipse = guess;
    t.detection.centre = guess.centre;
    t.detection.has_ellipse = false;
    t.detection.quality = 0;
    t.detection.covariance = Eigen::Matrix2d::Identity() / 12.0;
    return true;
  }
  if (t.coded && r.detection.id != t.id) return false;  // the dot went over to another target
  t.ellipse = r.dot;
  t.detection = r.detection;
  t.detection.id = t.id;
  return true;
}

bool TargetTracker::recover(const cv::Mat& grey, Track& t) {
  const double half = options_.search_window * std::max(t.ellipse.a, 4.0) * (t.coded ? 1.0 : 0.5);
  const cv::Rect roi(static_cast<int>(t.ellipse.centre.x() - half), static_cast<int>(t.ellipse.centre.y() - half),
                     static_cast<int>(2 * half), static_cast<int>(2 * half));
  const Detections& ds = (t.coded ? detector_ : plain_).detect(grey, roi);
  const TargetDetection* best = nullptr;
  for (const TargetDetection& d : ds) {
    if (t.coded && d.id != t.id) continue;
    if (!best || (d.centre - t.ellipse.centre).norm() < (best->centre - t.ellipse.centre).norm()) best = &d;
  }
  if (!best) return false;
  Ellipse e;
  e.centre = best->centre;
  e.a = best->semi_major;
  e.b = best->semi_minor;
  e.theta = best->angle;
  RefineResult r = (t.coded ? detector_ : plain_).refine(grey, e, t.polarity);
  if (!r.ok) return false;
  startTrack(r, t.id, t.coded);
  return true;
}

const Detections& TargetTracker::update(const cv::Mat& grey) {
  out_.clear();
  if (grey.empty() || grey.type() != CV_8UC1) return out_;
  const cv::Mat* frame = &grey;
  if (!grey.isContinuous()) {
    grey.copyTo(contiguous_);
    frame = &contiguous_;
  }
  // Zero-copy view: vpImage points into the frame's buffer (init() keeps its
  // row table when the size does not change).
  view_.init(const_cast<unsigned char*>(frame->ptr<unsigned char>(0)), static_cast<unsigned>(frame->rows),
             static_cast<unsigned>(frame->cols), false);
  ++counters_.frames;
  for (auto& p : pending_dots_) {
    RefineResult r = plain_.refine(*frame, p.second.dot, p.second.polarity);
    if (!r.ok) {  // keep the caller's ellipse and estimate levels from vpDot2 defaults
      r = p.second;
      r.dot_level = p.second.polarity == Polarity::Light ? 255 : 0;
      r.ground_level = 128;
    }
    startTrack(r, p.first, false);
  }
  pending_dots_.clear();
  const std::int64_t now = frame_++;
  if (now % options_.redetect_every == 0) fullDetection(*frame, now);
  bool coded_lost = false;
  for (auto& tp : tracks_) {
    Track& t = *tp;
    if (t.stamp == now) {  // fresh from this frame's full detection
      out_.push_back(t.detection);
      continue;
    }
    bool ok = follow(*frame, t);
    if (ok) {
      ++counters_.tracked;
    } else {
      ++counters_.lost;
      ok = recover(*frame, t);
      if (ok) ++counters_.recovered;
    }
    if (ok) out_.push_back(t.detection);
    else coded_lost = coded_lost || t.coded;
  }
  if (coded_lost && options_.redetect_on_loss) {  // this frame as a full detection sees it
    ++counters_.loss_redetections;
    fullDetection(*frame, now);
    out_.erase(std::remove_if(out_.begin(), out_.end(),
                              [](const TargetDetection& d) { return d.family != TargetFamily::PlainDot; }),
               out_.end());
    for (const auto& t : tracks_)
      if (t->coded && t->stamp == now) out_.push_back(t->detection);
  }
  std::sort(out_.begin(), out_.end(), [](const TargetDetection& a, const TargetDetection& b) { return a.id < b.id; });
  return out_;
}

}  // namespace stewart::vision::targets
