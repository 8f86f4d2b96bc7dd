#include "kinematics/pose_average.hpp"

#include "kinematics/small_math.hpp"

#include <algorithm>
#include <cmath>

namespace stewart {

namespace {
}  // namespace

PoseAverage averagePoses(const std::vector<Pose>& poses, const std::vector<Mat6>* covs,
                         const PoseAverageOptions& opt) {
  PoseAverage r;
  const std::size_t n = poses.size();
  if (covs && covs->size() != n) {
    r.reason = "frame covariances do not match the number of poses";
    return r;
  }
  if (static_cast<int>(n) < opt.min_used) {
    r.reason = "only " + std::to_string(n) + " measurements, at least " + std::to_string(opt.min_used) + " needed";
    return r;
  }
  for (const Pose& p : poses)
    if (!p.allFinite()) {
      r.reason = "a measurement contains NaN or inf";
      return r;
    }
  const Pose& ref = poses.front();
  std::vector<Vec6> d(n);
  for (std::size_t k = 0; k < n; ++k) d[k] = poseDifference(poses[k], ref);
  // Expected per-frame σ from the frames' own covariances (if given): a floor
  // under the MAD estimate, which is itself noisy for small K.
  Vec6 frame_sigma = Vec6::Zero();
  if (covs) {
    for (const Mat6& C : *covs) frame_sigma += C.diagonal().cwiseMax(0.0);
    frame_sigma = (frame_sigma / static_cast<double>(n)).cwiseSqrt();
  }
  Vec6 med, limit;
  for (int c = 0; c < 6; ++c) {
    std::vector<double> col(n);
    for (std::size_t k = 0; k < n; ++k) col[k] = d[k][c];
    med[c] = median(col);
    for (double& x : col) x = std::abs(x - med[c]);
    const double robust_sigma = std::max(1.4826 * median(col), frame_sigma[c]);
    const double floor = c < 3 ? opt.min_spread_mm : opt.min_spread_rad;
    limit[c] = robust_sigma > floor ? opt.reject_sigma * robust_sigma : std::numeric_limits<double>::infinity();
  }
  std::vector<std::size_t> keep;
  for (std::size_t k = 0; k < n; ++k) {
    bool good = true;
    for (int c = 0; c < 6; ++c) good = good && std::abs(d[k][c] - med[c]) <= limit[c];
    if (good) keep.push_back(k);
  }
  r.used = static_cast<int>(keep.size());
  r.rejected = static_cast<int>(n - keep.size());
  if (r.used < opt.min_used) {
    r.reason = "only " + std::to_string(r.used) + " of " + std::to_string(n) +
               " measurements agree with each other (the rest are outliers); at least " +
               std::to_string(opt.min_used) + " needed";
    return r;
  }
  Vec6 mean = Vec6::Zero();
  for (std::size_t k : keep) mean += d[k];
  mean /= r.used;
  for (std::size_t k : keep) r.scatter += (d[k] - mean) * (d[k] - mean).transpose();
  r.scatter /= std::max(1, r.used - 1);
  r.mean.t = ref.t + mean.head<3>();
  for (int c = 0; c < 3; ++c) r.mean.angles[c] = wrapAngle(ref.angles[c] + mean[3 + c]);
  r.covariance = r.scatter / r.used;
  if (covs) {
    Mat6 avg = Mat6::Zero();
    for (std::size_t k : keep) avg += (*covs)[k];
    avg /= r.used;
    const Mat6 from_frames = avg / r.used;
    if (from_frames.trace() > r.covariance.trace()) r.covariance = from_frames;
  }
  r.ok = true;
  return r;
}

}  // namespace stewart
