#include "vision/targets/detector.hpp"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>

namespace stewart::vision::targets {
namespace {

// TargetDetection::id of a dot whose ring did not read, between collect() and resolve().
constexpr int kUnreadRing = 0;

Ellipse ellipseOf(const TargetDetection& d) {
  Ellipse e;
  e.centre = d.ellipse_centre;
  e.a = d.semi_major;
  e.b = d.semi_minor;
  e.theta = d.angle;
  return e;
}

}  // namespace

RingTargetDetector::RingTargetDetector(const DetectorOptions& options)
    : options_(options), book_(options.bits, options.scheme) {
  pts_.reserve(256);
  dot_pixels_.reserve(4096);
  profile_.reserve(512);
  found_.reserve(256);
  out_.reserve(256);
}

const Detections& RingTargetDetector::detect(const cv::Mat& grey) {
  return detect(grey, cv::Rect(0, 0, grey.cols, grey.rows));
}

const Detections& RingTargetDetector::detect(const cv::Mat& grey_full, const cv::Rect& roi_in) {
  rejects_ = RejectCounts{};
  found_.clear();
  collect(grey_full, roi_in, found_);
  return resolve(found_);
}

void RingTargetDetector::collect(const cv::Mat& grey_full, const cv::Rect& roi_in, Detections& found) {
  if (grey_full.empty() || grey_full.type() != CV_8UC1 || !book_.size()) return;
  const cv::Rect roi = roi_in & cv::Rect(0, 0, grey_full.cols, grey_full.rows);
  if (roi.width < 8 || roi.height < 8) return;
  const cv::Mat grey = grey_full(roi);
  cand_.clear();
  cand_pol_.clear();
  mean_ready_ = false;
  if (options_.polarity != Polarity::Dark) findCandidates(grey, Polarity::Light);
  if (options_.polarity != Polarity::Light) findCandidates(grey, Polarity::Dark);
  rejects_.candidates += static_cast<int>(cand_.size());
  const std::size_t first = found.size();
  const Eigen::Vector2d offset(roi.x, roi.y);
  for (std::size_t i = 0; i < cand_.size(); ++i) {
    // A candidate in the code band of a larger target found before it is a piece
    // of that target's ring (one of its own code segments): not refined. (Plain
    // dots have no ring: their neighbours may be close.)
    if (options_.decode && isOwnRingPiece(cand_[i], offset, first, found)) {
      ++rejects_.ring_piece;
      continue;
    }
    refineCandidate(grey, i, offset, first, found);
  }
}

bool RingTargetDetector::isOwnRingPiece(const Ellipse& p, const Eigen::Vector2d& offset, std::size_t first,
                                        const Detections& found) {
  for (std::size_t k = first; k < found.size(); ++k) {
    const TargetDetection& d = found[k];
    if (d.id != kUnreadRing && d.semi_major * d.semi_minor > p.a * p.b && inCodeBand(ellipseOf(d), p.centre + offset))
      return true;
  }
  return false;
}

bool RingTargetDetector::inCodeBand(const Ellipse& e, const Eigen::Vector2d& p) {
  const double c = std::cos(e.theta), s = std::sin(e.theta);
  const Eigen::Vector2d u = p - e.centre;
  const double x = (c * u.x() + s * u.y()) / e.a, y = (-s * u.x() + c * u.y()) / e.b;
  const double rho2 = x * x + y * y;
  return rho2 >= kBandInner * kBandInner && rho2 <= kBandOuter * kBandOuter;
}

void RingTargetDetector::refineCandidate(const cv::Mat& grey, std::size_t i, const Eigen::Vector2d& offset,
                                         std::size_t first, Detections& found) {
  // A candidate on the dot of a target already found from another candidate
  // (e.g. the split of a dot merged with its ring) would refine to the same dot.
  const Eigen::Vector2d c = cand_[i].centre + offset;
  for (std::size_t k = first; k < found.size(); ++k)
    if ((found[k].ellipse_centre - c).norm() < 0.5 * found[k].semi_minor) {
      ++rejects_.duplicate;
      return;
    }
  RefineResult r = refine(grey, cand_[i], cand_pol_[i]);
  if (!r.ok && r.ring_unread) {  // kept for resolve() only (id kUnreadRing)
    TargetDetection u;
    u.id = kUnreadRing;
    u.quality = -1;
    u.centre = u.ellipse_centre = r.dot.centre + offset;
    u.semi_major = r.dot.a;
    u.semi_minor = r.dot.b;
    u.angle = r.dot.theta;
    found.push_back(u);
  }
  if (!r.ok) return;
  r.detection.centre += offset;
  r.detection.ellipse_centre += offset;
  found.push_back(r.detection);
}

const Detections& RingTargetDetector::resolve(Detections& found) {
  out_.clear();
  duplicates_.clear();
  // Dots whose rings did not read (e.g. targets of another N) stand where no
  // other target can: a detection inside such a dot's ring, smaller than that
  // dot, is a piece of its ring (a code segment taken for a dot, its "ring" read
  // from the real dot beside it) and is withheld. (A target's own segments
  // beside it are smaller than its dot: they never withhold it.)
  unread_.clear();
  for (const TargetDetection& d : found)
    if (d.id == kUnreadRing) unread_.push_back(d);
  found.erase(std::remove_if(found.begin(), found.end(), [](const TargetDetection& d) { return d.id == kUnreadRing; }),
              found.end());
  // Duplicates (one target found from several candidates): keep the best.
  std::sort(found.begin(), found.end(), [](const TargetDetection& a, const TargetDetection& b) {
    return a.quality > b.quality;
  });
  // Two detections whose rings overlap cannot both be targets (e.g. a code
  // segment of a steeply seen target taken for a dot): both are withheld.
  // (Plain dots have no ring: their neighbours may be close.)
  auto withinRing = [](const TargetDetection& o, const TargetDetection& d, double rho = 3.0) {
    return (ellipseOf(o).A().inverse() * (d.ellipse_centre - o.ellipse_centre)).norm() < rho;
  };
  conflict_.assign(found.size(), 0);
  for (std::size_t i = 0; i < found.size(); ++i) {
    const TargetDetection& d = found[i];
    bool dup = false;
    for (const TargetDetection& o : out_)
      if ((o.centre - d.centre).norm() < 0.5 * std::max(o.semi_minor, d.semi_minor)) dup = true;
    if (dup) { ++rejects_.duplicate; continue; }
    for (std::size_t j = 0; j < i; ++j) {
      const TargetDetection& o = found[j];
      if (options_.decode && (withinRing(o, d) || withinRing(d, o))) conflict_[i] = conflict_[j] = 1;
    }
    for (const TargetDetection& u : unread_)
      if ((u.ellipse_centre - d.ellipse_centre).norm() >= 0.5 * std::max(u.semi_minor, d.semi_minor) &&
          u.semi_major * u.semi_minor > d.semi_major * d.semi_minor && withinRing(u, d, kOutsideRing))
        conflict_[i] = 1;
    out_.push_back(d);
  }
  // One ID at two places in one image: neither can be trusted (e.g. a foreign
  // target misread, or two printed copies). Both leave the result for duplicateIds(),
  // also when one of them is withheld below (a ring piece still read that ID).
  duplicates_.clear();
  for (const TargetDetection& d : out_) {
    int same = 0;
    for (const TargetDetection& o : out_) same += o.id == d.id;
    if (d.id >= 1 && same > 1) duplicates_.push_back(d);
  }
  rejects_.duplicate_id += static_cast<int>(duplicates_.size());
  std::sort(duplicates_.begin(), duplicates_.end(), [](const TargetDetection& a, const TargetDetection& b) {
    return a.id != b.id ? a.id < b.id : a.centre.x() < b.centre.x();
  });
  std::size_t w = 0;
  for (const TargetDetection& d : out_) {
    if (std::any_of(duplicates_.begin(), duplicates_.end(), [&](const TargetDetection& x) { return x.id == d.id; }))
      continue;
    bool bad = false;
    for (std::size_t i = 0; i < found.size() && !bad; ++i)
      bad = conflict_[i] && found[i].ellipse_centre == d.ellipse_centre && found[i].id == d.id;
    if (bad) { ++rejects_.overlap; continue; }
    out_[w++] = d;
  }
  out_.resize(w);
  std::sort(out_.begin(), out_.end(), [](const TargetDetection& a, const TargetDetection& b) {
    return a.id != b.id ? a.id < b.id : a.centre.x() < b.centre.x();
  });
  return out_;
}

}  // namespace stewart::vision::targets
