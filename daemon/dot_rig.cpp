#include "daemon/dot_rig.hpp"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <random>

namespace stewart::daemon {

bool PinholeCamera::project(const Vec3& p_bb, Eigen::Vector2d& px) const {
  const Vec3 pc = cam_T_bb * p_bb;
  if (pc.z() <= 1e-9) return false;
  const Vec3 h = K * pc;
  px = h.head<2>() / h.z();
  return true;
}

PinholeCamera makeCamera(const DotCamera& c) {
  PinholeCamera cam;
  cam.K << c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1;
  // Camera axes in {bb}: z toward the look-at point, x = (−up) × z ... so that y points "down" (−up).
  const Vec3 z = (c.look_at_mm - c.position_mm).normalized();
  const Vec3 x = (-c.up).cross(z).normalized();
  const Vec3 y = z.cross(x);
  Mat3 bb_R_cam;
  bb_R_cam.col(0) = x;
  bb_R_cam.col(1) = y;
  bb_R_cam.col(2) = z;
  Eigen::Isometry3d bb_T_cam = Eigen::Isometry3d::Identity();
  bb_T_cam.linear() = bb_R_cam;
  bb_T_cam.translation() = c.position_mm;
  cam.cam_T_bb = bb_T_cam.inverse();
  cam.P = cam.K * cam.cam_T_bb.matrix().topRows<3>();
  return cam;
}

DotRig makeDotRig(const DotStageConfig& c) {
  DotRig rig;
  rig.camera[0] = makeCamera(c.camera[0]);
  rig.camera[1] = makeCamera(c.camera[1]);
  rig.targets_aa = c.targets_mm;
  rig.dot_radius_mm = c.dot_radius_mm;
  return rig;
}

cv::Mat makeBackground(int width, int height, std::uint64_t seed) {
  cv::Mat bg(height, width, CV_8UC1);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(40.0, 4.0);
  for (int r = 0; r < height; ++r) {
    auto* row = bg.ptr<std::uint8_t>(r);
    for (int c = 0; c < width; ++c) row[c] = cv::saturate_cast<std::uint8_t>(noise(rng));
  }
  return bg;
}

void renderDots(const DotRig& rig, int camera, const Pose& bb_T_aa, const cv::Mat& background, cv::Mat& out) {
  background.copyTo(out);
  const PinholeCamera& cam = rig.camera[static_cast<std::size_t>(camera)];
  const Eigen::Isometry3d T = toIsometry(bb_T_aa);
  constexpr int kBoundary = 48;
  constexpr int kShift = 4;  // sub-pixel vertices (1/16 px)
  std::array<cv::Point, kBoundary> poly;
  const Vec3 ex = T.linear().col(0), ey = T.linear().col(1);  // the dots lie in the x–y plane of {aa}
  for (const Vec3& a : rig.targets_aa) {
    const Vec3 centre = T * a;
    bool visible = true;
    for (int k = 0; k < kBoundary; ++k) {
      const double phi = 2.0 * M_PI * k / kBoundary;
      const Vec3 p = centre + rig.dot_radius_mm * (std::cos(phi) * ex + std::sin(phi) * ey);
      Eigen::Vector2d px;
      if (!cam.project(p, px)) {
        visible = false;
        break;
      }
      poly[static_cast<std::size_t>(k)] = cv::Point(static_cast<int>(std::lround(px.x() * (1 << kShift))),
                                                    static_cast<int>(std::lround(px.y() * (1 << kShift))));
    }
    if (!visible) continue;
    const cv::Point* pts = poly.data();
    const int n = kBoundary;
    cv::fillPoly(out, &pts, &n, 1, cv::Scalar(230), cv::LINE_AA, kShift);
  }
}

}  // namespace stewart::daemon
