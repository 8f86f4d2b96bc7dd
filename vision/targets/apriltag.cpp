#include "vision/targets/apriltag.hpp"

#include <visp3/core/vpImage.h>
#include <visp3/detection/vpDetectorAprilTag.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

namespace stewart::vision::targets {

AprilTagDetector::AprilTagDetector(const AprilTagOptions& options)
    : options_(options), detector_(std::make_unique<vpDetectorAprilTag>(vpDetectorAprilTag::TAG_36h11)) {
  detector_->setAprilTagQuadDecimate(options_.quad_decimate);
  detector_->setAprilTagNbThreads(std::max(1, options_.threads));
  detector_->setDisplayTag(false);
  out_.reserve(64);
}

AprilTagDetector::~AprilTagDetector() = default;

const Detections& AprilTagDetector::detect(const cv::Mat& grey_in) {
  out_.clear();
  if (grey_in.empty() || grey_in.type() != CV_8UC1 || grey_in.rows < 8 || grey_in.cols < 8) return out_;
  cv::Mat grey = grey_in.isContinuous() ? grey_in : grey_in.clone();
  // Zero-copy view of the frame buffer.
  vpImage<unsigned char> I(const_cast<unsigned char*>(grey.ptr<unsigned char>(0)), static_cast<unsigned>(grey.rows),
                           static_cast<unsigned>(grey.cols), false);
  detector_->detect(I);
  const std::vector<int> ids = detector_->getTagsId();
  for (std::size_t i = 0; i < detector_->getNbObjects() && i < ids.size(); ++i) {
    const std::vector<vpImagePoint>& poly = detector_->getPolygon(i);
    if (poly.size() != 4) continue;
    // The AprilTag library puts pixel centres at half-integers (measured: a
    // +0.5 px offset on renders); shift to the OpenCV convention.
    Eigen::Vector2d p[4];
    for (int k = 0; k < 4; ++k) p[k] = Eigen::Vector2d(poly[static_cast<std::size_t>(k)].get_u() - 0.5,
                                                       poly[static_cast<std::size_t>(k)].get_v() - 0.5);
    // Diagonals p0–p2 and p1–p3 as homogeneous lines; their intersection.
    const Eigen::Vector3d l1 = Eigen::Vector3d(p[0].x(), p[0].y(), 1).cross(Eigen::Vector3d(p[2].x(), p[2].y(), 1));
    const Eigen::Vector3d l2 = Eigen::Vector3d(p[1].x(), p[1].y(), 1).cross(Eigen::Vector3d(p[3].x(), p[3].y(), 1));
    const Eigen::Vector3d c = l1.cross(l2);
    if (std::abs(c.z()) < 1e-12) continue;
    TargetDetection d;
    d.id = ids[i];
    d.code = static_cast<std::uint32_t>(ids[i]);
    d.family = TargetFamily::AprilTag36h11;
    d.centre = c.head<2>() / c.z();
    const double s2 = options_.centre_sigma_px * options_.centre_sigma_px;
    d.covariance = s2 * Eigen::Matrix2d::Identity();
    d.quality = 1.0;
    const Eigen::Vector2d d1 = p[2] - p[0], d2 = p[3] - p[1];
    const bool first = d1.norm() >= d2.norm();
    d.semi_major = 0.5 * std::max(d1.norm(), d2.norm());
    d.semi_minor = 0.5 * std::min(d1.norm(), d2.norm());
    const Eigen::Vector2d maj = first ? d1 : d2;
    d.angle = std::atan2(maj.y(), maj.x());
    out_.push_back(d);
  }
  std::sort(out_.begin(), out_.end(), [](const TargetDetection& a, const TargetDetection& b) { return a.id < b.id; });
  return out_;
}

}  // namespace stewart::vision::targets
