// The detection of one target in one image: the type every target family
// (ring-coded targets of [V1], AprilTag 36h11) delivers and everything
// downstream (triangulation, clusters, the daemon) consumes.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace stewart::vision {

enum class TargetFamily : std::uint8_t {
  RingCodeSchneider = 0,  ///< circular coded target, DE19733466A1 bit order
  RingCodeCctDecode = 1,  ///< circular coded target, CCTDecode bit order
  AprilTag36h11 = 2,
  PlainDot = 3,           ///< uncoded circular dot (id −1 unless assigned by a tracker)
};

struct TargetDetection {
  int id = -1;                 ///< target ID in its family's numbering (>= 1 for ring codes)
  std::uint32_t code = 0;      ///< raw code as decoded (smallest rotation for ring codes)
  TargetFamily family = TargetFamily::RingCodeSchneider;
  /// Sub-pixel centre, OpenCV convention (x right, y down, integer
  /// coordinates at pixel centres).
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  /// Covariance of the centre (px²).
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Identity();
  /// 0 … 1, higher is better (ellipse-fit and decoding margins).
  double quality = 0;
  /// Imaged dot: ellipse semi-axes (px) and the major axis' angle (rad,
  /// from image x toward image y).
  double semi_major = 0, semi_minor = 0, angle = 0;
  /// Circular targets (ring codes, plain dots): the centre of the imaged dot's
  /// ellipse and its covariance, before any perspective correction of the
  /// detector. Under perspective the ellipse's centre is not the image of the
  /// circle's centre (eccentricity, ≈ r_px²·sin(tilt)/f); vision/stereo moves it
  /// to the image of the centre from the target's 3D plane (eccentricity.hpp).
  /// false: `centre` is the family's own estimate and is used as it is.
  bool has_ellipse = false;
  Eigen::Vector2d ellipse_centre = Eigen::Vector2d::Zero();
  Eigen::Matrix2d ellipse_covariance = Eigen::Matrix2d::Identity();
};

using Detections = std::vector<TargetDetection>;

/// What the ring detector withheld and what the tracker did on one image (or a pair, summed):
/// the status counters of a measurement ("targets.*" in the daemon). Zero where no ring targets are read.
struct DetectionCounts {
  int geometry = 0;      ///< ring arcs off the N-segment grid: a target of another N (RejectCounts::geometry)
  int overlap = 0;       ///< detections withheld because their rings overlap another dot
  int duplicate_id = 0;  ///< detections withheld because their ID was read at two places of one image
  int track_lost = 0;    ///< tracked targets lost and not found in their window (then a full detection)
  int full_detections = 0, tracked = 0;  ///< tracking: images fully detected / targets followed
  DetectionCounts& operator+=(const DetectionCounts& o) {
    geometry += o.geometry;
    overlap += o.overlap;
    duplicate_id += o.duplicate_id;
    track_lost += o.track_lost;
    full_detections += o.full_detections;
    tracked += o.tracked;
    return *this;
  }
};

}  // namespace stewart::vision
