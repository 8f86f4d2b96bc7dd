#include "daemon/dot_rig.hpp"

#include <opencv2/imgproc.hpp>

#include <Eigen/LU>

#include <algorithm>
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
  // The dots lie in the plane z = 0 of {aa}; that plane maps to the image by the
  // homography H = K·[r1 r2 t] of cam_T_aa, so H⁻¹ takes a pixel back onto it exactly.
  const Eigen::Isometry3d cam_T_aa = cam.cam_T_bb * toIsometry(bb_T_aa);
  Eigen::Matrix3d H;
  H.col(0) = cam_T_aa.linear().col(0);
  H.col(1) = cam_T_aa.linear().col(1);
  H.col(2) = cam_T_aa.translation();
  H = cam.K * H;
  const Eigen::Matrix3d Hinv = H.inverse();
  constexpr int kSub = 4;  // 4 × 4 samples per pixel: coverage in steps of 1/16
  const double r2 = rig.dot_radius_mm * rig.dot_radius_mm;
  for (const Vec3& a : rig.targets_aa) {
    Eigen::Vector2d c;
    if (!cam.project(toIsometry(bb_T_aa) * a, c)) continue;
    const double depth = (cam_T_aa * a).z();
    const int half = static_cast<int>(std::ceil(1.5 * cam.K(0, 0) * rig.dot_radius_mm / depth)) + 2;
    const int x0 = std::max(0, static_cast<int>(c.x()) - half), x1 = std::min(out.cols - 1, static_cast<int>(c.x()) + half);
    const int y0 = std::max(0, static_cast<int>(c.y()) - half), y1 = std::min(out.rows - 1, static_cast<int>(c.y()) + half);
    for (int y = y0; y <= y1; ++y) {
      auto* row = out.ptr<std::uint8_t>(y);
      for (int x = x0; x <= x1; ++x) {
        int inside = 0;
        for (int sy = 0; sy < kSub; ++sy)
          for (int sx = 0; sx < kSub; ++sx) {
            const Eigen::Vector3d p = Hinv * Eigen::Vector3d(x + (sx + 0.5) / kSub - 0.5, y + (sy + 0.5) / kSub - 0.5, 1.0);
            const double u = p.x() / p.z() - a.x(), v = p.y() / p.z() - a.y();
            inside += (u * u + v * v <= r2) ? 1 : 0;
          }
        if (inside == 0) continue;
        const double cover = static_cast<double>(inside) / (kSub * kSub);
        row[x] = cv::saturate_cast<std::uint8_t>(row[x] + cover * (230.0 - row[x]));
      }
    }
  }
}

}  // namespace stewart::daemon
