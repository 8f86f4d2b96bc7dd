#include "vision/stereo/render_view.hpp"

#include <opencv2/calib3d.hpp>

namespace stewart::vision {

bool targetHomography(const CameraIntrinsics& cam, const Eigen::Isometry3d& cam_T_target, double extent,
                      Eigen::Matrix3d& H) {
  std::vector<cv::Point2d> plane, image;
  for (int i = -2; i <= 2; ++i)
    for (int j = -2; j <= 2; ++j) {
      const Eigen::Vector3d X = cam_T_target * Eigen::Vector3d(extent * i / 2.0, extent * j / 2.0, 0.0);
      if (X.z() <= 1.0) return false;
      const Vec2 p = projectPoint(cam, X);
      if (p.x() < 0 || p.y() < 0 || p.x() > cam.width - 1 || p.y() > cam.height - 1) return false;
      plane.emplace_back(extent * i / 2.0, extent * j / 2.0);
      image.emplace_back(p.x(), p.y());
    }
  const cv::Mat h = cv::findHomography(plane, image, 0);
  if (h.empty()) return false;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) H(r, c) = h.at<double>(r, c);
  return true;
}

Eigen::Isometry3d facingCamera(const Eigen::Isometry3d& cam_T_target) {
  // Seen from the front, the target's +z points away from the camera.
  const Eigen::Vector3d view = cam_T_target.translation().normalized();
  if (cam_T_target.linear().col(2).dot(view) >= 0) return cam_T_target;
  return cam_T_target * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX());
}

void paintView(cv::Mat& canvas, const CameraIntrinsics& cam, const targets::RingCodebook& book, double r,
               const std::vector<PlacedTarget>& list, const ViewRenderOptions& opt,
               std::vector<RenderedTarget>* painted) {
  if (painted) painted->clear();
  for (const PlacedTarget& t : list) {
    RenderedTarget out;
    out.id = t.id;
    const Eigen::Isometry3d T = facingCamera(t.cam_T_target);
    Eigen::Matrix3d H;
    Eigen::Matrix3d H_dot;
    if (book.codeOf(t.id) && targetHomography(cam, T, 3.2 * r, H) && targetHomography(cam, T, r, H_dot)) {
      // Distortion is not projective: one homography over the whole target (±3.2 r) misplaces the
      // dot's edge by ~0.002 px; the dot gets its own, fitted over ±r (error ~10× smaller).
      targets::paintCodeRing(canvas, targets::ringTarget(book, t.id, r), H, opt.ink, opt.supersample);
      targets::paintDisc(canvas, r, H_dot, opt.ink, std::max(opt.supersample, opt.dot_supersample));
      out.painted = true;
      out.centre = projectPoint(cam, T.translation());
    }
    if (painted) painted->push_back(out);
  }
}

}  // namespace stewart::vision
