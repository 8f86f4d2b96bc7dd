#include "vision/stereo/render_view.hpp"

#include "vision/targets/coverage_paint.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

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

Eigen::Matrix3d canvasToPatch(int x0, int y0, int s) {
  Eigen::Matrix3d S;
  S << s, 0, s * (-x0) + 0.5 * (s - 1), 0, s, s * (-y0) + 0.5 * (s - 1), 0, 0, 1;
  return S;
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
      const targets::RingTarget target = targets::ringTarget(book, t.id, r);
      const int dot_ss = std::max(opt.supersample, opt.dot_supersample);
      if (!(opt.blur_sigma_px > 0)) {
        targets::paintCodeRing(canvas, target, H, opt.ink, opt.supersample);
        targets::paintDisc(canvas, r, H_dot, opt.ink, dot_ss);
      } else {
        // The target's box (3 r and the blur's reach) in the canvas, painted s times finer, blurred,
        // area-averaged and added (targets do not overlap: coverage and blur are linear).
        const int s = std::max(1, opt.optical_oversample);
        const double margin = 2 + 4 * opt.blur_sigma_px;
        const Eigen::Vector4d b = targets::homographyBounds(H, 3.2 * r, 64);
        const cv::Rect box = cv::Rect(cv::Point(static_cast<int>(std::floor(b(0) - margin)), static_cast<int>(std::floor(b(1) - margin))),
                                      cv::Point(static_cast<int>(std::ceil(b(2) + margin)) + 1, static_cast<int>(std::ceil(b(3) + margin)) + 1)) &
                             cv::Rect(0, 0, canvas.cols, canvas.rows);
        if (box.width > 0 && box.height > 0) {
          const Eigen::Matrix3d S = canvasToPatch(box.x, box.y, s);
          cv::Mat fine = targets::makeCanvas(cv::Size(box.width * s, box.height * s), 0.0), blurred, coarse;
          targets::paintCodeRing(fine, target, S * H, opt.ink - opt.ground, std::max(1, opt.supersample / s));
          targets::paintDisc(fine, r, S * H_dot, opt.ink - opt.ground, std::max(1, dot_ss / s));
          cv::GaussianBlur(fine, blurred, cv::Size(0, 0), opt.blur_sigma_px * s, opt.blur_sigma_px * s,
                           cv::BORDER_CONSTANT);
          cv::resize(blurred, coarse, box.size(), 0, 0, cv::INTER_AREA);
          canvas(box) += coarse;
        }
      }
      out.painted = true;
      out.centre = projectPoint(cam, T.translation());
    }
    if (painted) painted->push_back(out);
  }
}

}  // namespace stewart::vision
