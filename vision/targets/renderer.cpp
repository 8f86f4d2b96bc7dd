#include "vision/targets/renderer.hpp"

#include "kinematics/small_math.hpp"

#include "vision/targets/coverage_paint.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace stewart::vision::targets {
namespace {


// Coverage model of a target in its plane: inside(p) and the distance from p
// to the nearest boundary (exact for circles, a lower bound elsewhere).
struct RingShape {
  double r;
  int bits;
  std::uint32_t segments;
  bool ring;  // false: plain disc
  bool dot = true;  // false: the code ring alone (the dot painted separately)

  bool inside(double x, double y) const {
    const double rho2 = x * x + y * y;
    if (rho2 <= r * r) return dot;
    if (!ring || rho2 < 4 * r * r || rho2 >= 9 * r * r) return false;
    double phi = std::atan2(y, x);
    if (phi < 0) phi += kTwoPi;
    int k = static_cast<int>(phi / (kTwoPi / bits));
    if (k >= bits) k = bits - 1;
    return (segments >> k) & 1u;
  }

  double boundaryDistance(double x, double y) const {
    const double rho = std::hypot(x, y);
    double d = dot ? std::abs(rho - r) : 1e300;
    if (!ring) return d;
    d = std::min({d, std::abs(rho - 2 * r), std::abs(rho - 3 * r)});
    if (rho > 2 * r - d && rho < 3 * r + d) {
      double phi = std::atan2(y, x);
      if (phi < 0) phi += kTwoPi;
      const double seg = kTwoPi / bits;
      const double f = phi / seg - std::floor(phi / seg);
      const double dphi = std::min(f, 1.0 - f) * seg;
      d = std::min(d, rho * std::sin(std::min(dphi, kTwoPi / 4)));
    }
    return d;
  }
};

void paintShape(cv::Mat& canvas, const RingShape& shape, const Eigen::Matrix3d& H, double ink, int ss) {
  paintCoverage(canvas, shape, (shape.ring ? 3.0 : 1.0) * shape.r * 1.02, H, ink, ss, 128);
}

}  // namespace

RingTarget ringTarget(const RingCodebook& book, int id, double dot_radius) {
  RingTarget t;
  t.bits = book.bits();
  t.segments = book.segmentsOf(book.codeOf(id).value());
  t.dot_radius = dot_radius;
  return t;
}

Eigen::Matrix3d homographyFromPose(const Eigen::Matrix3d& K, const Eigen::Isometry3d& camera_T_target) {
  Eigen::Matrix3d M;
  M.col(0) = camera_T_target.linear().col(0);
  M.col(1) = camera_T_target.linear().col(1);
  M.col(2) = camera_T_target.translation();
  return K * M;
}

Eigen::Vector2d applyHomography(const Eigen::Matrix3d& H, const Eigen::Vector2d& p) {
  const Eigen::Vector3d q = H * Eigen::Vector3d(p.x(), p.y(), 1.0);
  return q.head<2>() / q.z();
}

cv::Mat makeCanvas(cv::Size size, double ground) { return cv::Mat(size, CV_32FC1, cv::Scalar(ground)); }

void paintRingTarget(cv::Mat& canvas, const RingTarget& target, const Eigen::Matrix3d& H, double ink,
                     int supersample) {
  paintShape(canvas, RingShape{target.dot_radius, target.bits, target.segments, true}, H, ink, supersample);
}

void paintCodeRing(cv::Mat& canvas, const RingTarget& target, const Eigen::Matrix3d& H, double ink,
                   int supersample) {
  RingShape s{target.dot_radius, target.bits, target.segments, true};
  s.dot = false;
  paintShape(canvas, s, H, ink, supersample);
}

void paintDisc(cv::Mat& canvas, double radius, const Eigen::Matrix3d& H, double ink, int supersample) {
  paintShape(canvas, RingShape{radius, 8, 0, false}, H, ink, supersample);
}

Shade defaultShade(Polarity polarity) {
  return polarity == Polarity::Dark ? Shade{220.0, 30.0} : Shade{30.0, 220.0};
}

cv::Mat renderScene(cv::Size size, const std::vector<SceneTarget>& targets, const Shade& shade,
                    const FinishOptions& options, int supersample) {
  cv::Mat canvas = makeCanvas(size, shade.ground);
  for (const SceneTarget& t : targets) paintRingTarget(canvas, t.target, t.H, shade.ink, supersample);
  return finishImage(canvas, options);
}

cv::Mat finishImage(const cv::Mat& canvas, const FinishOptions& o) {
  CV_Assert(canvas.type() == CV_32FC1);
  cv::Mat f;
  if (o.blur_sigma_px > 0)
    cv::GaussianBlur(canvas, f, cv::Size(0, 0), o.blur_sigma_px, o.blur_sigma_px, cv::BORDER_REPLICATE);
  else
    f = canvas.clone();
  if (o.noise_sigma > 0) {
    cv::Mat n(f.size(), CV_32FC1);
    cv::RNG rng(o.seed);
    rng.fill(n, cv::RNG::NORMAL, 0.0, o.noise_sigma);
    f += n;
  }
  cv::Mat out;
  f.convertTo(out, CV_8U);  // rounds to nearest and saturates
  return out;
}

}  // namespace stewart::vision::targets
