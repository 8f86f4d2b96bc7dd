#include "daemon/dot_stage.hpp"

#include "daemon/rigid_fit.hpp"

#include <Eigen/SVD>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdio>

namespace stewart::daemon {

namespace {

void setReason(std::string& s, const char* fmt, int a, int b, int c) {
  char buf[160];
  std::snprintf(buf, sizeof buf, fmt, a, b, c);
  s.assign(buf);  // fits the capacity reserved by the worker: no allocation
}

/// Linear triangulation (DLT) of one point seen at x0 by P0 and at x1 by P1.
bool triangulate(const Eigen::Matrix<double, 3, 4>& P0, const Eigen::Vector2d& x0,
                 const Eigen::Matrix<double, 3, 4>& P1, const Eigen::Vector2d& x1, Vec3& X) {
  Eigen::Matrix4d A;
  A.row(0) = x0.x() * P0.row(2) - P0.row(0);
  A.row(1) = x0.y() * P0.row(2) - P0.row(1);
  A.row(2) = x1.x() * P1.row(2) - P1.row(0);
  A.row(3) = x1.y() * P1.row(2) - P1.row(1);
  for (int i = 0; i < 4; ++i) A.row(i).normalize();
  const Eigen::JacobiSVD<Eigen::Matrix4d> svd(A, Eigen::ComputeFullV);
  const Eigen::Vector4d h = svd.matrixV().col(3);
  if (std::abs(h(3)) < 1e-12) return false;
  X = h.head<3>() / h(3);
  return X.allFinite();
}

}  // namespace

DotStage::DotStage(const DotStageConfig& cfg, const MeasurementConfig& m, const Pose& home, int width, int height)
    : cfg_(cfg), m_(m), rig_(makeDotRig(cfg)), home_(home) {
  const int f = cfg_.coarse_factor;
  small_.create(height / f, width / f, CV_8UC1);
  mask_.create(small_.rows, small_.cols, CV_8UC1);
  stack_.resize(static_cast<std::size_t>(small_.rows) * static_cast<std::size_t>(small_.cols));
  const std::size_t nt = rig_.targets_aa.size();
  for (int c = 0; c < 2; ++c) {
    blobs_[static_cast<std::size_t>(c)].resize(static_cast<std::size_t>(cfg_.max_blobs));
    blob_of_target_[static_cast<std::size_t>(c)].assign(nt, -1);
  }
  a_.resize(nt);
  b_.resize(nt);
  ids_.resize(nt);
}

int DotStage::findBlobs(const cv::Mat& img, int camera) {
  const int f = cfg_.coarse_factor;
  if (f > 1) cv::resize(img, small_, small_.size(), 0, 0, cv::INTER_AREA);
  else img.copyTo(small_);
  mask_.setTo(0);
  const int rows = small_.rows, cols = small_.cols;
  const auto thr = static_cast<std::uint8_t>(cfg_.threshold);
  auto& blobs = blobs_[static_cast<std::size_t>(camera)];
  int n = 0;
  const double floor_level = 0.5 * cfg_.threshold;  // weights start above this grey level
  for (int r = 0; r < rows && n < cfg_.max_blobs; ++r) {
    const auto* row = small_.ptr<std::uint8_t>(r);
    auto* mrow = mask_.ptr<std::uint8_t>(r);
    for (int c = 0; c < cols && n < cfg_.max_blobs; ++c) {
      if (row[c] < thr || mrow[c]) continue;
      // Flood fill (4-connected) from (r, c) on the small image; bounding box.
      int top = 0;
      stack_[static_cast<std::size_t>(top++)] = r * cols + c;
      mrow[c] = 1;
      int r0 = r, r1 = r, c0 = c, c1 = c, area = 0;
      while (top > 0) {
        const int idx = stack_[static_cast<std::size_t>(--top)];
        const int y = idx / cols, x = idx % cols;
        ++area;
        r0 = std::min(r0, y); r1 = std::max(r1, y); c0 = std::min(c0, x); c1 = std::max(c1, x);
        const int ny[4] = {y - 1, y + 1, y, y};
        const int nx[4] = {x, x, x - 1, x + 1};
        for (int k = 0; k < 4; ++k) {
          if (ny[k] < 0 || ny[k] >= rows || nx[k] < 0 || nx[k] >= cols) continue;
          auto& m = mask_.at<std::uint8_t>(ny[k], nx[k]);
          if (m || small_.at<std::uint8_t>(ny[k], nx[k]) < thr) continue;
          m = 1;
          stack_[static_cast<std::size_t>(top++)] = ny[k] * cols + nx[k];
        }
      }
      if (area < 2) continue;  // isolated bright noise
      // Sub-pixel centre at full resolution over the blob's box (plus a margin).
      const int x0 = std::max(0, c0 * f - 2 * f - 2), x1 = std::min(img.cols - 1, (c1 + 1) * f + 2 * f + 1);
      const int y0 = std::max(0, r0 * f - 2 * f - 2), y1 = std::min(img.rows - 1, (r1 + 1) * f + 2 * f + 1);
      double sw = 0, sx = 0, sy = 0;
      for (int y = y0; y <= y1; ++y) {
        const auto* p = img.ptr<std::uint8_t>(y);
        for (int x = x0; x <= x1; ++x) {
          const double w = p[x] - floor_level;
          if (w <= 0) continue;
          sw += w;
          sx += w * x;
          sy += w * y;
        }
      }
      if (sw <= 0) continue;
      blobs[static_cast<std::size_t>(n)] = Blob{Eigen::Vector2d(sx / sw, sy / sw), sw, -1};
      ++n;
    }
  }
  n_blobs_[static_cast<std::size_t>(camera)] = n;
  return n;
}

void DotStage::identify(int camera, const Pose& predicted) {
  auto& blobs = blobs_[static_cast<std::size_t>(camera)];
  auto& of_target = blob_of_target_[static_cast<std::size_t>(camera)];
  std::fill(of_target.begin(), of_target.end(), -1);
  const int nb = n_blobs_[static_cast<std::size_t>(camera)];
  for (int i = 0; i < nb; ++i) blobs[static_cast<std::size_t>(i)].id = -1;
  const Eigen::Isometry3d T = toIsometry(predicted);
  const PinholeCamera& cam = rig_.camera[static_cast<std::size_t>(camera)];
  const double gate2 = cfg_.match_gate_px * cfg_.match_gate_px;
  // One-to-one nearest neighbour: a blob goes to the target whose prediction is closest.
  std::array<double, kMaxTargets> best{};
  for (std::size_t j = 0; j < rig_.targets_aa.size() && j < static_cast<std::size_t>(kMaxTargets); ++j) {
    Eigen::Vector2d pred;
    if (!cam.project(T * rig_.targets_aa[j], pred)) continue;
    int arg = -1;
    double d2min = gate2;
    for (int i = 0; i < nb; ++i) {
      const double d2 = (blobs[static_cast<std::size_t>(i)].centre - pred).squaredNorm();
      if (d2 < d2min) { d2min = d2; arg = i; }
    }
    if (arg < 0) continue;
    Blob& b = blobs[static_cast<std::size_t>(arg)];
    if (b.id >= 0) {
      if (best[static_cast<std::size_t>(b.id)] <= d2min) continue;
      of_target[static_cast<std::size_t>(b.id)] = -1;
    }
    b.id = static_cast<int>(j);
    best[j] = d2min;
    of_target[j] = arg;
  }
}

void DotStage::triangulateMatched(int& n, int& rejected) {
  n = 0;
  rejected = 0;
  const auto& L = blob_of_target_[0];
  const auto& R = blob_of_target_[1];
  for (std::size_t j = 0; j < rig_.targets_aa.size(); ++j) {
    if (L[j] < 0 || R[j] < 0) continue;
    const Eigen::Vector2d& xl = blobs_[0][static_cast<std::size_t>(L[j])].centre;
    const Eigen::Vector2d& xr = blobs_[1][static_cast<std::size_t>(R[j])].centre;
    Vec3 X;
    Eigen::Vector2d pl, pr;
    if (!triangulate(rig_.camera[0].P, xl, rig_.camera[1].P, xr, X) || !rig_.camera[0].project(X, pl) ||
        !rig_.camera[1].project(X, pr) || (pl - xl).norm() > 3.0 || (pr - xr).norm() > 3.0) {
      ++rejected;  // inconsistent pair (wrong identification or occlusion)
      continue;
    }
    a_[static_cast<std::size_t>(n)] = rig_.targets_aa[j];
    b_[static_cast<std::size_t>(n)] = X;
    ids_[static_cast<std::size_t>(n)] = static_cast<int>(j) + 1;
    ++n;
  }
}

void DotStage::measure(const StereoInput& in, Measurement& out) {
  out.n_targets = 0;
  out.rms_residual_mm = 0;
  out.reason.clear();
  for (auto& d : out.detections) d.clear();
  if (!in.left || !in.right || in.left->type() != CV_8UC1 || in.right->type() != CV_8UC1 ||
      in.left->size() != in.right->size() || in.left->rows / cfg_.coarse_factor != small_.rows ||
      in.left->cols / cfg_.coarse_factor != small_.cols) {
    out.status = MeasureStatus::InvalidInput;
    out.reason.assign("images are not two 8-bit grey images of the configured size");
    return;
  }
  const Pose predicted = have_last_ ? last_ : home_;
  const cv::Mat* img[2] = {in.left, in.right};
  for (int c = 0; c < 2; ++c) {
    findBlobs(*img[c], c);
    identify(c, predicted);
  }
  // Triangulate the targets identified in both images; when the prediction was
  // rough (some targets unmatched), identify once more from the fitted pose.
  int n = 0, rejected = 0;
  triangulateMatched(n, rejected);
  if (n >= m_.min_targets && n < static_cast<int>(rig_.targets_aa.size())) {
    const RigidFitResult first = rigidFit(a_.data(), b_.data(), n, m_.min_sigma_mm);
    Pose refined;
    if (first.ok && poseFromIsometry(first.bb_T_aa, refined).ok) {
      identify(0, refined);
      identify(1, refined);
      int n2 = 0, rejected2 = 0;
      triangulateMatched(n2, rejected2);
      if (n2 >= n) {
        n = n2;
        rejected = rejected2;
      } else {
        identify(0, predicted);  // keep the first identification
        identify(1, predicted);
        triangulateMatched(n, rejected);
      }
    }
  }
  for (int c = 0; c < 2; ++c) {
    auto& det = out.detections[static_cast<std::size_t>(c)];
    const auto& blobs = blobs_[static_cast<std::size_t>(c)];
    for (int i = 0; i < n_blobs_[static_cast<std::size_t>(c)] && det.size() < det.capacity(); ++i) {
      vision::TargetDetection d;
      d.id = blobs[static_cast<std::size_t>(i)].id >= 0 ? blobs[static_cast<std::size_t>(i)].id + 1 : -1;
      d.centre = blobs[static_cast<std::size_t>(i)].centre;
      d.quality = d.id > 0 ? 1.0 : 0.0;
      det.push_back(d);
    }
  }
  if (n < m_.min_targets) {
    have_last_ = false;
    out.status = rejected > 0 && n + rejected >= m_.min_targets ? MeasureStatus::Triangulation : MeasureStatus::TooFewTargets;
    setReason(out.reason, "%d targets triangulated (%d rejected), need %d", n, rejected, m_.min_targets);
    return;
  }
  const RigidFitResult fit = rigidFit(a_.data(), b_.data(), n, m_.min_sigma_mm);
  Pose pose;
  if (!fit.ok || !poseFromIsometry(fit.bb_T_aa, pose).ok) {
    have_last_ = false;
    out.status = MeasureStatus::PoseFailed;
    setReason(out.reason, "rigid fit of %d targets failed (collinear or gimbal lock)", n, 0, 0);
    return;
  }
  out.status = MeasureStatus::Ok;
  out.pose = pose;
  out.quaternion = Eigen::Quaterniond(fit.bb_T_aa.linear());
  out.covariance = fit.covariance;
  out.rms_residual_mm = fit.rms_mm;
  out.n_targets = std::min(n, kMaxTargets);
  for (int i = 0; i < out.n_targets; ++i) out.target_ids[static_cast<std::size_t>(i)] = ids_[static_cast<std::size_t>(i)];
  last_ = pose;
  have_last_ = true;
}

}  // namespace stewart::daemon
