#include "sim/render.hpp"

#include "kinematics/workspace.hpp"
#include "vision/stereo/render_view.hpp"
#include "vision/targets/coverage_paint.hpp"
#include "vision/targets/renderer.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <thread>
#include <cstdio>
#include <cstdlib>

namespace stewart::sim {

namespace tg = vision::targets;
using Eigen::Isometry3d;
using Eigen::Vector3d;

namespace {

std::uint64_t splitmix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// Smooth value noise in [0, 1) of a 2-D point (cell size 1), deterministic in the seed.
double valueNoise(double x, double y, std::uint64_t seed) {
  const double fx = std::floor(x), fy = std::floor(y);
  const auto h = [&](double i, double j) {
    const std::uint64_t k = splitmix(seed ^ (static_cast<std::uint64_t>(static_cast<std::int64_t>(i)) * 0x1f123bb5ULL) ^
                                     (static_cast<std::uint64_t>(static_cast<std::int64_t>(j)) * 0x5f356495ULL));
    return static_cast<double>(k >> 11) * (1.0 / 9007199254740992.0);
  };
  const double tx = x - fx, ty = y - fy;
  const double sx = tx * tx * (3 - 2 * tx), sy = ty * ty * (3 - 2 * ty);
  const double a = h(fx, fy), b = h(fx + 1, fy), c = h(fx, fy + 1), d = h(fx + 1, fy + 1);
  return (a + (b - a) * sx) * (1 - sy) + (c + (d - c) * sx) * sy;
}

cv::Point2f toCv(const vision::Vec2& p) { return {static_cast<float>(p.x()), static_cast<float>(p.y())}; }

// ---------------------------------------------------------------------------
// The [V1] renderer's coverage model (vision/targets/renderer.cpp), for speed:
// the same area averaging with s×s sub-samples at edge pixels, with a polynomial
// atan2 (error ≤ 1.2e-5 rad: < 0.001 px at the ring) and sqrt for hypot.
// ---------------------------------------------------------------------------
constexpr double kTwoPi = 6.283185307179586;

double fastAtan2(double y, double x) {
  const double ax = std::abs(x), ay = std::abs(y);
  const double mx = std::max(ax, ay);
  if (mx == 0) return 0;
  const double a = std::min(ax, ay) / mx, s2 = a * a;
  // Minimax polynomial of atan on [0, 1] (max error ≈ 1e-5 rad).
  double r = ((((0.0208351 * s2 - 0.0851330) * s2 + 0.1801410) * s2 - 0.3302995) * s2 + 0.9998660) * a;
  if (ay > ax) r = 1.5707963267948966 - r;
  if (x < 0) r = 3.141592653589793 - r;
  return y < 0 ? -r : r;
}

struct FastRing {
  double r;
  int bits;
  std::uint32_t segments;
  bool ring;
  double seg;        // 2π / bits
  bool dot = true;   // false: the code ring alone (the dot is painted through its own homography)

  bool inside(double x, double y) const {
    const double rho2 = x * x + y * y;
    if (rho2 <= r * r) return dot;
    if (!ring || rho2 < 4 * r * r || rho2 >= 9 * r * r) return false;
    double phi = fastAtan2(y, x);
    if (phi < 0) phi += kTwoPi;
    int k = static_cast<int>(phi / seg);
    if (k >= bits) k = bits - 1;
    return (segments >> k) & 1u;
  }
  double boundaryDistance(double x, double y) const {
    const double rho = std::sqrt(x * x + y * y);
    double d = std::abs(rho - r);
    if (!ring) return d;
    d = dot ? std::min({d, std::abs(rho - 2 * r), std::abs(rho - 3 * r)}) : std::min(std::abs(rho - 2 * r), std::abs(rho - 3 * r));
    if (rho > 2 * r - d && rho < 3 * r + d) {
      double phi = fastAtan2(y, x);
      if (phi < 0) phi += kTwoPi;
      const double f = phi / seg - std::floor(phi / seg);
      const double dphi = std::min(f, 1.0 - f) * seg;
      d = std::min(d, rho * std::sin(std::min(dphi, kTwoPi / 4)));
    }
    return d;
  }
};

void paintFast(cv::Mat& canvas, const FastRing& shape, const Eigen::Matrix3d& H, double ink, int ss) {
  vision::targets::paintCoverage(canvas, shape, (shape.ring ? 3.0 : 1.0) * shape.r * 1.02 * 1.002, H, ink, ss, 64);
}

}  // namespace

// A target's code ring and dot through the optics, to be added to the pixel-blurred image (CameraView::paintOptics).
// Outside the anonymous namespace: CameraView (declared in render.hpp) holds them, and in the unity build this file
// is an included one, where a member of anonymous-namespace type is an error (-Wsubobject-linkage).
struct OpticalPatch {
  cv::Rect box;
  cv::Mat add;  // CV_32FC1 of box's size
};

namespace {
void addPatch(const OpticalPatch& p, cv::Mat& image, const cv::Rect& region) {
  const cv::Rect i = p.box & region;
  if (i.area() > 0) image(i) += p.add(i - p.box.tl());
}
}  // namespace

bool segmentBlocked(const Scene& s, const Isometry3d& B_T_A, const Vector3d& from, const Vector3d& to) {
  // Plate: the cylinder r ≤ R, −thickness ≤ z ≤ 0 in {A}.
  const Isometry3d A_T_B = B_T_A.inverse();
  const Vector3d a = A_T_B * from, d = A_T_B * to - a;
  const double zlo = -s.plate_thickness_mm, zhi = 0.0;
  double t0 = 0, t1 = 1;
  bool in_slab = true;
  if (std::abs(d.z()) < 1e-12) {
    in_slab = a.z() >= zlo && a.z() <= zhi;
  } else {
    double ta = (zlo - a.z()) / d.z(), tb = (zhi - a.z()) / d.z();
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    in_slab = t0 <= t1;
  }
  if (in_slab) {
    const Eigen::Vector2d axy = a.head<2>(), dxy = d.head<2>();
    double t = dxy.squaredNorm() > 1e-12 ? -axy.dot(dxy) / dxy.squaredNorm() : t0;
    t = std::clamp(t, t0, t1);
    if ((axy + t * dxy).squaredNorm() <= s.plate_radius_mm * s.plate_radius_mm) return true;
  }
  // Legs: cylinders between the base and platform joints.
  const double r = 0.5 * s.leg_diameter_mm;
  for (int i = 0; i < kLegs; ++i)
    if (segmentDistance(from, to, s.geometry.B[static_cast<std::size_t>(i)],
                        B_T_A * s.geometry.A[static_cast<std::size_t>(i)]) < r)
      return true;
  return false;
}

// ---------------------------------------------------------------------------
// One camera
// ---------------------------------------------------------------------------
class CameraView {
 public:
  CameraView(const Scene& s, int which, const RenderOptions& o, const tg::RingCodebook& book);
  void render(const Pose& platform, std::uint64_t frame, cv::Mat& out, ViewInfo* info, bool present);
  void paintDynamic(const Pose& platform, bool present, std::chrono::steady_clock::time_point& t1,
                    std::chrono::steady_clock::time_point& t2);
  void applyNoise(const cv::Mat& src, const cv::Rect& r, std::size_t off, cv::Mat& out) const;

 private:
  struct BaseTarget {
    int id = 0;
    bool inside = false;
    bool behind_tool = false;  // partly covered by the tool bar (static)
    std::array<Vector3d, 9> samples;  // centre and 8 points just outside the backing disc, in {B}
    cv::Rect box, box_q;              // painted pixels; plus the blur's reach
    OpticalPatch optics;
  };

  // Paints a target (backing disc, then the coded target) through the camera model; with `optics` and
  // optics-first rendering on, the coded target goes into *optics instead (paintOptics).
  bool paintTarget(cv::Mat& canvas, const cv::Point& origin, const Isometry3d& cam_T_target, int id,
                   cv::Rect* box, int ss, OpticalPatch* optics = nullptr) const;
  bool paintOptics(const Isometry3d& T, const tg::RingTarget& t, OpticalPatch& out) const;
  void addOptics(cv::Mat& blurred, const cv::Rect& region, bool base, bool platform) const;
  std::vector<cv::Point2f> projectCircle(const Isometry3d& cam_T_frame, double radius, double z, int n) const;
  // Does the tool (static, in front of everything) cover part of the target's code ring?
  bool behindTool(const Isometry3d& cam_T_target) const;
  void makeBackground();

  const Scene& s_;
  const RenderOptions& o_;
  const tg::RingCodebook& book_;
  vision::CameraIntrinsics cam_;
  Isometry3d cam_T_B_;
  Vector3d C_B_;
  int W_, H_, margin_, ksize_;
  double r_;  // dot radius (mm)
  cv::Mat bg_f_, all_f_, bg_q_, all_q_, tool_mask_, plate_tex_;
  std::vector<BaseTarget> base_;
  std::vector<OpticalPatch> ee_optics_, aa_optics_;  // the tool's (static), the platform's (this frame)
  cv::Mat noise_;  // CV_16S, 16 × σ × N(0, 1), 2 × W × H values
  cv::Mat frame_q_, work_f_, blur_f_, warp8_, mask_;
  // Cache of the last dynamic region (reused while the platform stands still).
  std::array<bool, vision::kMaxClusterTargets> visible_{};
  std::vector<cv::Rect> runs_;  // the refreshed runs of tiles
  cv::Mat tiles_;
  ViewInfo cached_;
  Pose last_pose_;
  bool last_present_ = true, cache_ok_ = false;
};

CameraView::CameraView(const Scene& s, int which, const RenderOptions& o, const tg::RingCodebook& book)
    : s_(s), o_(o), book_(book) {
  cam_ = which == 0 ? s.rig.left : s.rig.right;
  const Isometry3d cam_T_left = which == 0 ? Isometry3d::Identity() : s.right_T_left();
  cam_T_B_ = cam_T_left * s.B_T_cam.inverse();
  C_B_ = cam_T_B_.inverse().translation();
  W_ = cam_.width;
  H_ = cam_.height;
  const int reach = o.blur_sigma_px > 0 ? static_cast<int>(std::ceil(3.0 * o.blur_sigma_px)) : 0;
  ksize_ = 2 * reach + 1;
  margin_ = reach + 1;
  r_ = 0.5 * s.layout.dot_diameter_mm;
  makeBackground();
  frame_q_.create(H_, W_, CV_16UC1);
  work_f_.create(H_, W_, CV_32FC1);
  blur_f_.create(H_, W_, CV_32FC1);
  warp8_.create(H_, W_, CV_8UC1);
  mask_.create(H_, W_, CV_8UC1);
  tiles_.create((H_ + 63) / 64, (W_ + 63) / 64, CV_8UC1);
  cv::Mat n(1, 2 * W_ * H_, CV_32FC1);
  cv::RNG rng(splitmix(o.seed * 2 + static_cast<std::uint64_t>(which)));
  rng.fill(n, cv::RNG::NORMAL, 0.0, 16.0 * o.noise_sigma);
  n.convertTo(noise_, CV_16SC1);
}

std::vector<cv::Point2f> CameraView::projectCircle(const Isometry3d& cam_T_frame, double radius, double z,
                                                   int n) const {
  std::vector<cv::Point2f> pts;
  pts.reserve(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    const double a = 2 * M_PI * k / n;
    const Vector3d X = cam_T_frame * Vector3d(radius * std::cos(a), radius * std::sin(a), z);
    if (X.z() > 1.0) pts.push_back(toCv(vision::projectPoint(cam_, X)));
  }
  return pts;
}

bool CameraView::behindTool(const Isometry3d& cam_T_target) const {
  const Isometry3d T = vision::facingCamera(cam_T_target);
  std::vector<cv::Point2f> pts = projectCircle(T, 3.3 * r_, 0.0, 24);
  const Vector3d c = T.translation();
  if (c.z() > 1) pts.push_back(toCv(vision::projectPoint(cam_, c)));
  for (const auto& p : pts) {
    const int x = static_cast<int>(std::lround(p.x)), y = static_cast<int>(std::lround(p.y));
    if (x >= 0 && y >= 0 && x < W_ && y < H_ && tool_mask_.at<std::uint8_t>(y, x)) return true;
  }
  return false;
}

bool CameraView::paintTarget(cv::Mat& canvas, const cv::Point& origin, const Isometry3d& cam_T_target, int id,
                             cv::Rect* box, int ss, OpticalPatch* optics) const {
  const Isometry3d T = vision::facingCamera(cam_T_target);
  Eigen::Matrix3d H;
  const double rb = o_.backing_radius_factor * r_;
  if (!book_.codeOf(id) || !vision::targetHomography(cam_, T, rb, H)) return false;
  Eigen::Matrix3d shift = Eigen::Matrix3d::Identity();
  shift(0, 2) = -origin.x;
  shift(1, 2) = -origin.y;
  const Eigen::Matrix3d Hc = shift * H;
  const tg::RingTarget t = tg::ringTarget(book_, id, r_);
  paintFast(canvas, FastRing{rb, 8, 0, false, kTwoPi / 8}, Hc, o_.backing, 2);
  if (optics) *optics = {};
  const bool optical = optics && o_.blur_sigma_px > 0 && o_.optical_oversample > 0 && paintOptics(T, t, *optics);
  if (!optical) paintFast(canvas, FastRing{r_, t.bits, t.segments, true, kTwoPi / t.bits}, Hc, o_.ink, ss);
  if (box) {
    const Eigen::Vector4d b = tg::homographyBounds(H, 1.05 * rb, 32);
    *box = cv::Rect(cv::Point(static_cast<int>(std::floor(b(0))) - 2, static_cast<int>(std::floor(b(1))) - 2),
                    cv::Point(static_cast<int>(std::ceil(b(2))) + 3, static_cast<int>(std::ceil(b(3))) + 3)) &
           cv::Rect(0, 0, W_, H_);
  }
  return true;
}

// Optics before pixels, as vision::paintView: the ring through its homography over 3.2 r, the dot through its
// own over r (the distortion's non-projective part), both s times finer with ink − backing on zero, blurred
// there with σ·s, area-averaged onto the pixels. Under them the backing disc is uniform, and coverage and blur
// are linear, so this added to the pixel-blurred backing is the target's lens-then-sensor image.
bool CameraView::paintOptics(const Isometry3d& T, const tg::RingTarget& t, OpticalPatch& out) const {
  Eigen::Matrix3d H_ring, H_dot;
  if (!vision::targetHomography(cam_, T, 3.2 * r_, H_ring) || !vision::targetHomography(cam_, T, r_, H_dot))
    return false;
  const int s = o_.optical_oversample;
  const double margin = 2 + 4 * o_.blur_sigma_px;
  const Eigen::Vector4d b = tg::homographyBounds(H_ring, 3.2 * r_, 64);
  out.box = cv::Rect(cv::Point(static_cast<int>(std::floor(b(0) - margin)), static_cast<int>(std::floor(b(1) - margin))),
                     cv::Point(static_cast<int>(std::ceil(b(2) + margin)) + 1, static_cast<int>(std::ceil(b(3) + margin)) + 1)) &
            cv::Rect(0, 0, W_, H_);
  if (out.box.area() <= 0) return false;
  const Eigen::Matrix3d S = vision::canvasToPatch(out.box.x, out.box.y, s);
  cv::Mat fine(out.box.height * s, out.box.width * s, CV_32FC1, cv::Scalar(0)), blurred;
  const double ink = o_.ink - o_.backing;
  FastRing ring{r_, t.bits, t.segments, true, kTwoPi / t.bits};
  ring.dot = false;
  paintFast(fine, ring, S * H_ring, ink, std::max(1, o_.supersample / s));
  paintFast(fine, FastRing{r_, 8, 0, false, kTwoPi / 8}, S * H_dot, ink, std::max(1, o_.dot_supersample / s));
  cv::GaussianBlur(fine, blurred, cv::Size(0, 0), o_.blur_sigma_px * s, o_.blur_sigma_px * s, cv::BORDER_CONSTANT);
  cv::resize(blurred, out.add, out.box.size(), 0, 0, cv::INTER_AREA);
  return true;
}

// The targets' optical patches over `region` of the blurred image: the tool's always, the visible base
// targets' and the platform's of this frame when asked.
void CameraView::addOptics(cv::Mat& blurred, const cv::Rect& region, bool base, bool platform) const {
  for (const OpticalPatch& p : ee_optics_) addPatch(p, blurred, region);
  if (base)
    for (std::size_t k = 0; k < base_.size(); ++k)
      if (visible_[k]) addPatch(base_[k].optics, blurred, region);
  if (platform)
    for (const OpticalPatch& p : aa_optics_) addPatch(p, blurred, region);
}

void CameraView::makeBackground() {
  const std::uint64_t seed = splitmix(o_.seed ^ 0xbac6ULL);
  // 1. The room by ray casting on a quarter-resolution grid: base plate, tiled floor, wall behind.
  const int qw = W_ / 4, qh = H_ / 4;
  cv::Mat q(qh, qw, CV_32FC1);
  const Isometry3d B_T_cam = cam_T_B_.inverse();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  struct Box { double x0, y0, x1, y1, v; };
  std::vector<Box> boxes;
  if (o_.clutter)
    for (int k = 0; k < 14; ++k) {
      const double a = 2 * M_PI * u(rng), d = 650 + 900 * u(rng), w = 80 + 250 * u(rng), h = 60 + 200 * u(rng);
      boxes.push_back({d * std::cos(a), d * std::sin(a), d * std::cos(a) + w, d * std::sin(a) + h, 70 + 60 * u(rng)});
    }
  const double base_radius = 420, wall_y = 2200;
  for (int v = 0; v < qh; ++v)
    for (int c = 0; c < qw; ++c) {
      vision::Vec2 xy;
      float val = 34;
      if (vision::pixelToNormalised(cam_, vision::Vec2(4 * c + 1.5, 4 * v + 1.5), xy)) {
        const Vector3d d = B_T_cam.linear() * Vector3d(xy.x(), xy.y(), 1.0);
        const double tf = d.z() < -1e-9 ? -C_B_.z() / d.z() : 1e300;
        const double tw = d.y() > 1e-9 ? (wall_y - C_B_.y()) / d.y() : 1e300;
        if (tf < tw && tf < 1e12) {
          const Vector3d P = C_B_ + tf * d;
          if (P.head<2>().norm() < base_radius) {
            val = static_cast<float>(56 + 10 * valueNoise(P.x() / 40, P.y() / 40, seed) +
                                     4 * valueNoise(P.x() / 7, P.y() / 7, seed + 1));
            if (std::abs(P.head<2>().norm() - base_radius) < 6) val = 30;  // chamfer
          } else {
            const double tx = P.x() / 250, ty = P.y() / 250;
            const bool grout = std::abs(tx - std::round(tx)) * 250 < 4 || std::abs(ty - std::round(ty)) * 250 < 4;
            const bool odd = (static_cast<long>(std::floor(tx)) + static_cast<long>(std::floor(ty))) & 1;
            val = static_cast<float>(grout ? 28 : (odd ? 40 : 47) + 8 * valueNoise(P.x() / 90, P.y() / 90, seed + 2));
            for (const Box& b : boxes)
              if (P.x() > b.x0 && P.x() < b.x1 && P.y() > b.y0 && P.y() < b.y1) val = static_cast<float>(b.v);
          }
        } else if (tw < 1e12) {
          const Vector3d P = C_B_ + tw * d;
          val = static_cast<float>(38 + 12 * valueNoise(P.x() / 300, P.z() / 300, seed + 3) +
                                   (std::fmod(std::abs(P.x()), 900) < 12 ? 25 : 0));
        }
      }
      q.at<float>(v, c) = val;
    }
  cv::resize(q, bg_f_, cv::Size(W_, H_), 0, 0, cv::INTER_LINEAR);
  cv::Mat grain(H_, W_, CV_32FC1);
  cv::RNG crng(seed);
  crng.fill(grain, cv::RNG::NORMAL, 0.0, 2.5);
  bg_f_ += grain;

  // 2. Bright screw heads on the base plate (clutter the detector must reject), clear of the targets.
  if (o_.clutter) {
    const Isometry3d cam_T_bbt = cam_T_B_ * s_.layout.B_T_bb * s_.bb_offset;
    for (int k = 0; k < 10; ++k) {
      const double a = 2 * M_PI * (k + 0.5 * u(rng)) / 10, rad = 380;
      Isometry3d T = cam_T_B_;
      T.translate(Vector3d(rad * std::cos(a), rad * std::sin(a), 0));
      bool near = false;
      for (std::size_t j = 0; j < s_.layout.bb.ids.size(); ++j)
        near |= ((cam_T_bbt * s_.trueInCluster(Scene::Cluster::bb, j)) - T.translation()).norm() < 70;
      Eigen::Matrix3d H;
      if (!near && vision::targetHomography(cam_, vision::facingCamera(T), 8, H)) tg::paintDisc(bg_f_, 6, H, 190, 2);
    }
  }

  // 3. The auxiliary tool: a 44 mm bar along x with a cross piece, its targets on top.
  tool_mask_ = cv::Mat::zeros(H_, W_, CV_8UC1);
  {
    const Isometry3d cam_T_ee = cam_T_B_ * s_.B_T_ee;
    double x_max = 0;
    for (const auto& p : s_.layout.ee.nominal) x_max = std::max(x_max, p.x());
    double ymin = 0, ymax = 0;
    for (const auto& p : s_.layout.ee.nominal) { ymin = std::min(ymin, p.y()); ymax = std::max(ymax, p.y()); }
    const double xc = 0.5 * x_max, rb = o_.backing_radius_factor * r_ + 8;
    const std::array<std::array<double, 4>, 2> rects{{{-rb, -22, x_max + rb, 22}, {xc - 22, ymin - rb, xc + 22, ymax + rb}}};
    for (const auto& rc : rects) {
      std::vector<cv::Point> poly;
      const double cx[4] = {rc[0], rc[2], rc[2], rc[0]}, cy[4] = {rc[1], rc[1], rc[3], rc[3]};
      bool ok = true;
      for (int e = 0; e < 4; ++e)
        for (int k = 0; k < 16; ++k) {
          const double f = k / 16.0;
          const Vector3d X = cam_T_ee * Vector3d(cx[e] + f * (cx[(e + 1) % 4] - cx[e]), cy[e] + f * (cy[(e + 1) % 4] - cy[e]), 0);
          if (X.z() <= 1) { ok = false; continue; }
          const vision::Vec2 p = vision::projectPoint(cam_, X);
          poly.emplace_back(static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y())));
        }
      if (!ok) continue;
      const cv::Point* pp = poly.data();
      const int np = static_cast<int>(poly.size());
      cv::fillPoly(bg_f_, &pp, &np, 1, cv::Scalar(92));
      cv::fillPoly(tool_mask_, &pp, &np, 1, cv::Scalar(255));
    }
    for (std::size_t k = 0; k < s_.layout.ee.ids.size(); ++k) {
      Isometry3d T = cam_T_ee;
      T.translate(s_.trueInCluster(Scene::Cluster::ee, k));
      cv::Rect box;
      OpticalPatch optics;
      if (paintTarget(bg_f_, {0, 0}, T, s_.layout.ee.ids[k], &box, o_.supersample, &optics)) {
        tool_mask_(box).setTo(255);
        if (optics.box.area() > 0) ee_optics_.push_back(std::move(optics));
      }
    }
  }

  // 4. The base targets: in all_f_ only (they can be hidden).
  all_f_ = bg_f_.clone();
  const Isometry3d B_T_bbt = s_.layout.B_T_bb * s_.bb_offset;
  const double rs = 3.15 * r_;  // just outside the code ring
  for (std::size_t k = 0; k < s_.layout.bb.ids.size(); ++k) {
    BaseTarget b;
    b.id = s_.layout.bb.ids[k];
    Isometry3d B_T_t = B_T_bbt;
    B_T_t.translate(s_.trueInCluster(Scene::Cluster::bb, k));
    b.samples[0] = B_T_t.translation();
    for (int j = 0; j < 8; ++j)
      b.samples[static_cast<std::size_t>(j + 1)] =
          B_T_t * Vector3d(rs * std::cos(M_PI * j / 4), rs * std::sin(M_PI * j / 4), 0);
    b.behind_tool = behindTool(cam_T_B_ * B_T_t);
    b.inside = paintTarget(all_f_, {0, 0}, cam_T_B_ * B_T_t, b.id, &b.box, o_.supersample, &b.optics);
    if (b.inside) {
      const cv::Rect u = b.optics.box.area() > 0 ? (b.box | b.optics.box) : b.box;
      b.box_q = cv::Rect(u.x - margin_, u.y - margin_, u.width + 2 * margin_, u.height + 2 * margin_) & cv::Rect(0, 0, W_, H_);
    }
    base_.push_back(b);
  }

  // 5. Blurred, the targets' optical patches added (all base targets in all_q_), 12.4 fixed point.
  auto finish = [&](const cv::Mat& f, cv::Mat& qout, bool base) {
    cv::Mat b;
    if (o_.blur_sigma_px > 0) cv::GaussianBlur(f, b, cv::Size(ksize_, ksize_), o_.blur_sigma_px, o_.blur_sigma_px, cv::BORDER_REPLICATE);
    else b = f.clone();
    visible_.fill(base);
    addOptics(b, cv::Rect(0, 0, W_, H_), base, false);
    b.convertTo(qout, CV_16UC1, 16.0);
  };
  finish(bg_f_, bg_q_, false);
  finish(all_f_, all_q_, true);
  visible_.fill(false);

  // 6. The platform plate's top: brushed metal, bolt heads, a centre bore (texture 1 px = 1 mm).
  const int n = static_cast<int>(std::ceil(2 * s_.plate_radius_mm)) + 2;
  plate_tex_.create(n, n, CV_8UC1);
  for (int v = 0; v < n; ++v)
    for (int c = 0; c < n; ++c) {
      const double x = c - 0.5 * n, y = v - 0.5 * n;
      double val = 64 + 7 * valueNoise(x / 60, y / 60, seed + 5) + 5 * valueNoise(x / 2, y / 30, seed + 6);
      const double rr = std::hypot(x, y);
      if (rr < 45) val = 26;
      for (int j = 0; j < 6; ++j) {
        const double a = M_PI / 6 + j * M_PI / 3;
        if (std::hypot(x - 225 * std::cos(a), y - 225 * std::sin(a)) < 9) val = 32;
      }
      if (rr > s_.plate_radius_mm - 4) val = 48;  // chamfer
      plate_tex_.at<std::uint8_t>(v, c) = cv::saturate_cast<std::uint8_t>(val);
    }
}

// dst = clamp(round((q + noise) / 16)) in 16-bit lanes (vectorised): q ≤ 16·255 plus the
// noise (16σ·N) stays inside int16 for σ ≤ 50.
static void noiseRow(const std::uint16_t* __restrict q, const std::int16_t* __restrict nz, std::uint8_t* __restrict dst,
                     int n) {
  for (int i = 0; i < n; ++i) {
    std::int16_t v = static_cast<std::int16_t>(static_cast<std::int16_t>(q[i]) + nz[i] + 8);
    v = std::max<std::int16_t>(v, 0);
    v = std::min<std::int16_t>(v, 4095);
    dst[i] = static_cast<std::uint8_t>(v >> 4);
  }
}

void CameraView::applyNoise(const cv::Mat& src, const cv::Rect& r, std::size_t off, cv::Mat& out) const {
  const std::int16_t* table = noise_.ptr<std::int16_t>() + off;
  for (int y = r.y; y < r.y + r.height; ++y)
    noiseRow(src.ptr<std::uint16_t>(y) + r.x, table + static_cast<std::size_t>(y) * static_cast<std::size_t>(W_) + r.x,
             out.ptr<std::uint8_t>(y) + r.x, r.width);
}

void CameraView::render(const Pose& platform, std::uint64_t frame, cv::Mat& out, ViewInfo* info_out, bool present) {
  using Clock = std::chrono::steady_clock;
  const auto ms = [](Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
  const auto t0 = Clock::now();
  auto t1 = t0, t2 = t0, t3 = t0;
  // Only what changes is rendered: a platform standing still (a dwell) reuses the last dynamic region.
  const bool same = cache_ok_ && present == last_present_ && platform.t == last_pose_.t &&
                    platform.angles == last_pose_.angles;
  if (!same) {
    paintDynamic(platform, present, t1, t2);
    t3 = Clock::now();
    last_pose_ = platform;
    last_present_ = present;
    cache_ok_ = true;
  }
  // Sensor noise from the table at a seeded offset, 8 bits: the static image, the visible base
  // targets' patches, then the dynamic region.
  const auto t4 = Clock::now();
  out.create(H_, W_, CV_8UC1);
  const std::size_t N = static_cast<std::size_t>(W_) * static_cast<std::size_t>(H_);
  const std::size_t span = static_cast<std::size_t>(noise_.cols) - N + 1;
  const std::size_t off = static_cast<std::size_t>(splitmix(o_.seed * 0x2545f4914f6cdd1dULL + frame) % span);
  applyNoise(bg_q_, cv::Rect(0, 0, W_, H_), off, out);
  for (std::size_t k = 0; k < base_.size(); ++k)
    if (visible_[k]) applyNoise(all_q_, base_[k].box_q, off, out);
  for (const cv::Rect& r : runs_) applyNoise(frame_q_, r, off, out);
  if (info_out) {
    *info_out = cached_;
    info_out->ms_static = ms(t0, t1);
    info_out->ms_paint = ms(t1, t2);
    info_out->ms_blur = ms(t2, t3);
    info_out->ms_noise = ms(t4, Clock::now());
  }
}

void CameraView::paintDynamic(const Pose& platform, bool present, std::chrono::steady_clock::time_point& t1,
                              std::chrono::steady_clock::time_point& t2) {
  using Clock = std::chrono::steady_clock;
  ViewInfo* info = &cached_;
  const bool body = o_.occlusion && present;
  const Isometry3d B_T_A = toIsometry(platform);
  const Isometry3d cam_T_A = cam_T_B_ * B_T_A;
  const cv::Rect image(0, 0, W_, H_);
  if (info) {
    info->painted.clear();
    info->hidden.clear();
    info->outside.clear();
  }
  // 1. Which base targets are seen (whole target and a rim of its backing unobstructed).
  std::array<bool, vision::kMaxClusterTargets>& visible = visible_;
  visible.fill(false);
  for (std::size_t k = 0; k < base_.size(); ++k) {
    const BaseTarget& b = base_[k];
    if (!b.inside) {
      if (info) info->outside.push_back(b.id);
      continue;
    }
    bool blocked = b.behind_tool;
    if (body && !blocked)
      for (const Vector3d& p : b.samples)
        if ((blocked = segmentBlocked(s_, B_T_A, C_B_, p))) break;
    visible[k] = !blocked;
    if (info) (blocked ? info->hidden : info->painted).push_back(b.id);
  }
  // 2. The region that changes: plate, legs, platform targets.
  std::vector<cv::Point2f> top, rim, pts;
  std::array<std::array<cv::Point2f, 4>, kLegs> legs{};
  std::array<bool, kLegs> leg_ok{};
  if (body) {
    top = projectCircle(cam_T_A, s_.plate_radius_mm, 0.0, 72);
    rim = top;
    const auto bottom = projectCircle(cam_T_A, s_.plate_radius_mm, -s_.plate_thickness_mm, 72);
    rim.insert(rim.end(), bottom.begin(), bottom.end());
    pts = rim;
    for (int i = 0; i < kLegs; ++i) {
      const Vector3d P0 = cam_T_B_ * s_.geometry.B[static_cast<std::size_t>(i)];
      const Vector3d P1 = cam_T_A * s_.geometry.A[static_cast<std::size_t>(i)];
      if (P0.z() <= 1 || P1.z() <= 1) continue;
      const vision::Vec2 a = vision::projectPoint(cam_, P0), b = vision::projectPoint(cam_, P1);
      vision::Vec2 nrm(-(b - a).y(), (b - a).x());
      if (nrm.norm() < 1e-9) continue;
      nrm.normalize();
      const double ra = 0.5 * s_.leg_diameter_mm * cam_.fx / P0.z(), rb = 0.5 * s_.leg_diameter_mm * cam_.fx / P1.z();
      legs[static_cast<std::size_t>(i)] = {toCv(a + ra * nrm), toCv(b + rb * nrm), toCv(b - rb * nrm), toCv(a - ra * nrm)};
      leg_ok[static_cast<std::size_t>(i)] = true;
      pts.insert(pts.end(), legs[static_cast<std::size_t>(i)].begin(), legs[static_cast<std::size_t>(i)].end());
    }
  }
  const std::size_t pts_targets_from = pts.size();
  for (std::size_t k = 0; k < (present ? s_.layout.aa.ids.size() : 0); ++k) {
    const Vector3d X = cam_T_A * (s_.layout.A_T_aa * s_.aa_offset * s_.trueInCluster(Scene::Cluster::aa, k));
    if (X.z() <= 1) continue;
    const vision::Vec2 p = vision::projectPoint(cam_, X);
    const double rpx = 1.2 * o_.backing_radius_factor * r_ * cam_.fx / X.z();
    pts.emplace_back(static_cast<float>(p.x() - rpx), static_cast<float>(p.y() - rpx));
    pts.emplace_back(static_cast<float>(p.x() + rpx), static_cast<float>(p.y() + rpx));
  }
  cv::Rect D;
  if (!pts.empty()) D = cv::boundingRect(pts) & image;
  if (info) info->dynamic = D;

  t1 = t2 = Clock::now();
  runs_.clear();
  // 4. The dynamic region: paint unblurred, blur, write back.
  if (D.area() > 0) {
    t1 = Clock::now();
    // The 64-px tiles the moving content touches (the convex hulls of each shape's corner tiles,
    // dilated by one tile), merged into horizontal runs: only they are refreshed from the static
    // background, blurred and written back.
    constexpr int kTile = 64;
    tiles_.setTo(0);
    auto mark = [&](const cv::Point2f* p, std::size_t n) {
      std::vector<cv::Point> c, h;
      for (std::size_t i = 0; i < n; ++i)
        c.emplace_back(static_cast<int>(std::floor(p[i].x / kTile)), static_cast<int>(std::floor(p[i].y / kTile)));
      cv::convexHull(c, h);
      cv::fillConvexPoly(tiles_, h, cv::Scalar(255));
    };
    if (body) {
      if (!rim.empty()) mark(rim.data(), rim.size());
      for (int i = 0; i < kLegs; ++i)
        if (leg_ok[static_cast<std::size_t>(i)]) mark(legs[static_cast<std::size_t>(i)].data(), 4);
    }
    for (std::size_t k = pts_targets_from; k + 1 < pts.size(); k += 2) {
      const cv::Point2f q[4] = {pts[k], {pts[k + 1].x, pts[k].y}, pts[k + 1], {pts[k].x, pts[k + 1].y}};
      mark(q, 4);
    }
    cv::dilate(tiles_, tiles_, cv::Mat::ones(3, 3, CV_8U));
    runs_.clear();
    for (int r = 0; r < tiles_.rows; ++r) {
      const std::uint8_t* row = tiles_.ptr<std::uint8_t>(r);
      for (int c = 0; c < tiles_.cols;) {
        if (!row[c]) { ++c; continue; }
        int e = c;
        while (e + 1 < tiles_.cols && row[e + 1]) ++e;
        const cv::Rect run = cv::Rect(c * kTile, r * kTile, (e - c + 1) * kTile, kTile) & image;
        if (run.area() > 0) runs_.push_back(run);
        c = e + 1;
      }
    }
    auto grown = [&](const cv::Rect& r) {
      return cv::Rect(r.x - margin_, r.y - margin_, r.width + 2 * margin_, r.height + 2 * margin_) & image;
    };
    for (const cv::Rect& r : runs_) bg_f_(grown(r)).copyTo(work_f_(grown(r)));
    for (std::size_t k = 0; k < base_.size(); ++k)
      if (visible[k]) all_f_(base_[k].box).copyTo(work_f_(base_[k].box));
    const cv::Rect F = image;  // painting in image coordinates
    cv::Mat roi = work_f_;
    const cv::Point2f o(static_cast<float>(F.x), static_cast<float>(F.y));
    auto shifted = [&](const std::vector<cv::Point2f>& v) {
      std::vector<cv::Point> r;
      r.reserve(v.size());
      for (const auto& p : v) r.emplace_back(static_cast<int>(std::lround(p.x - o.x)), static_cast<int>(std::lround(p.y - o.y)));
      return r;
    };
    if (body) {
      // Legs (below the plate), then the plate's rim and its textured top.
      for (int i = 0; i < kLegs; ++i) {
        if (!leg_ok[static_cast<std::size_t>(i)]) continue;
        const auto& q = legs[static_cast<std::size_t>(i)];
        cv::fillConvexPoly(roi, shifted({q.begin(), q.end()}), cv::Scalar(84));
        // A highlight along the leg (a lit cylinder).
        const cv::Point2f c0 = 0.5f * (q[0] + q[3]), c1 = 0.5f * (q[1] + q[2]);
        const std::vector<cv::Point2f> hl{c0 + 0.45f * (q[0] - c0), c1 + 0.45f * (q[1] - c1), c1 + 0.1f * (q[1] - c1),
                                          c0 + 0.1f * (q[0] - c0)};
        cv::fillConvexPoly(roi, shifted(hl), cv::Scalar(118));
      }
      std::vector<cv::Point2f> hull;
      if (rim.size() >= 3) {
        cv::convexHull(rim, hull);
        cv::fillConvexPoly(roi, shifted(hull), cv::Scalar(40));
      }
      if (top.size() >= 3) {
        // Homography plate plane (mm) → image, fitted to distorted projections.
        std::vector<cv::Point2f> plane, img;
        const double R = s_.plate_radius_mm;
        for (int i = -2; i <= 2; ++i)
          for (int j = -2; j <= 2; ++j) {
            const Vector3d X = cam_T_A * Vector3d(R * i / 2.0, R * j / 2.0, 0.0);
            if (X.z() <= 1) continue;
            plane.emplace_back(static_cast<float>(R * i / 2.0), static_cast<float>(R * j / 2.0));
            img.push_back(toCv(vision::projectPoint(cam_, X)));
          }
        const cv::Mat Hp = plane.size() >= 4 ? cv::findHomography(plane, img, 0) : cv::Mat();
        const cv::Rect Tb = (cv::boundingRect(top) - cv::Point(F.x, F.y)) & cv::Rect(0, 0, F.width, F.height);
        if (!Hp.empty() && Tb.area() > 0) {
          // Only the top's bounding box is warped and masked.
          const double h = 0.5 * plate_tex_.cols;
          const cv::Mat S = (cv::Mat_<double>(3, 3) << 1, 0, -h, 0, 1, -h, 0, 0, 1);
          const cv::Mat T = (cv::Mat_<double>(3, 3) << 1, 0, -(F.x + Tb.x), 0, 1, -(F.y + Tb.y), 0, 0, 1);
          const cv::Mat M = T * Hp * S;
          cv::Mat warped = warp8_(cv::Rect(0, 0, Tb.width, Tb.height));
          cv::Mat mask = mask_(cv::Rect(0, 0, Tb.width, Tb.height));
          cv::warpPerspective(plate_tex_, warped, M, Tb.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(48));
          mask.setTo(0);
          std::vector<cv::Point> poly = shifted(top);
          for (auto& p : poly) p -= Tb.tl();
          cv::fillConvexPoly(mask, poly, cv::Scalar(255));
          cv::Mat dst = roi(Tb);
          for (int y = 0; y < Tb.height; ++y) {
            const std::uint8_t* w = warped.ptr<std::uint8_t>(y);
            const std::uint8_t* m = mask.ptr<std::uint8_t>(y);
            float* d = dst.ptr<float>(y);
            for (int x = 0; x < Tb.width; ++x)
              if (m[x]) d[x] = w[x];
          }
        }
      }
    }
    // Platform targets.
    aa_optics_.clear();
    for (std::size_t k = 0; k < (present ? s_.layout.aa.ids.size() : 0); ++k) {
      Isometry3d T = cam_T_A * s_.layout.A_T_aa * s_.aa_offset;
      T.translate(s_.trueInCluster(Scene::Cluster::aa, k));
      if (behindTool(T)) {
        if (info) info->hidden.push_back(s_.layout.aa.ids[k]);
        continue;
      }
      OpticalPatch optics;
      const bool ok = paintTarget(roi, F.tl(), T, s_.layout.aa.ids[k], nullptr, o_.supersample, &optics);
      if (optics.box.area() > 0) aa_optics_.push_back(std::move(optics));
      if (info) (ok ? info->painted : info->outside).push_back(s_.layout.aa.ids[k]);
    }
    // The tool stands in front of all of it.
    for (const cv::Rect& r : runs_) bg_f_(grown(r)).copyTo(work_f_(grown(r)), tool_mask_(grown(r)));
    t2 = Clock::now();
    for (const cv::Rect& r : runs_) {
      // The blur reads the refreshed margin around the run (not BORDER_ISOLATED).
      if (o_.blur_sigma_px > 0)
        cv::GaussianBlur(work_f_(r), blur_f_(r), cv::Size(ksize_, ksize_), o_.blur_sigma_px, o_.blur_sigma_px,
                         cv::BORDER_REPLICATE);
      else
        work_f_(r).copyTo(blur_f_(r));
      addOptics(blur_f_, r, true, true);
      blur_f_(r).convertTo(frame_q_(r), CV_16UC1, 16.0);
    }
  } else if (info && present) {
    for (int id : s_.layout.aa.ids) info->outside.push_back(id);
  }
  if (info)
    for (int id : s_.layout.ee.ids) info->painted.push_back(id);

}

// ---------------------------------------------------------------------------

StereoRenderer::StereoRenderer(const Scene& scene, const RenderOptions& opt) : scene_(scene), opt_(opt) {
  const tg::RingScheme scheme = scene_.layout.family == vision::TargetFamily::RingCodeCctDecode ? tg::RingScheme::CctDecode
                                                                                               : tg::RingScheme::Schneider;
  book_ = std::make_unique<tg::RingCodebook>(scene_.layout.bits, scheme);
  for (int c = 0; c < 2; ++c) views_[static_cast<std::size_t>(c)] = std::make_unique<CameraView>(scene_, c, opt_, *book_);
}

StereoRenderer::~StereoRenderer() = default;

void StereoRenderer::render(const Pose& platform, std::uint64_t frame, cv::Mat& left, cv::Mat& right,
                            ViewInfo* left_info, ViewInfo* right_info, bool platform_present) {
  if (opt_.threads >= 2) {
    std::thread t([&] { views_[1]->render(platform, frame, right, right_info, platform_present); });
    views_[0]->render(platform, frame, left, left_info, platform_present);
    t.join();
    return;
  }
  views_[0]->render(platform, frame, left, left_info, platform_present);
  views_[1]->render(platform, frame, right, right_info, platform_present);
}

}  // namespace stewart::sim
