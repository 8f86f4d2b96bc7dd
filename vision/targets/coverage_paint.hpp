// Painting a planar shape into a float canvas by its exact pixel coverage: the
// shape lives in its own plane, the homography H maps the plane to pixels.
// Pixels whose footprint (the image→plane Jacobian) lies wholly inside or
// outside the shape take 1 or 0; those near its boundary are super-sampled
// ss × ss. Used by the [V1] target renderer and by the [E1] simulator's fast
// renderer, with their own Shape types:
//   bool inside(double x, double y) const;           // the point of the plane is inked
//   double boundaryDistance(double x, double y) const;  // ≤ the distance to the nearest edge
// Edge pixels are sampled on a sheared ss × ss grid (ss² distinct rows and columns).
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>

namespace stewart::vision::targets {

/// Image bounds (x0, y0, x1, y1) of the circle of `radius` about the plane's origin under H, from
/// `samples` points of it.
inline Eigen::Vector4d homographyBounds(const Eigen::Matrix3d& H, double radius, int samples) {
  Eigen::Vector4d b(1e300, 1e300, -1e300, -1e300);
  for (int i = 0; i < samples; ++i) {
    const double a = 6.283185307179586 * i / samples;
    const Eigen::Vector3d p = H * Eigen::Vector3d(radius * std::cos(a), radius * std::sin(a), 1.0);
    b(0) = std::min(b(0), p.x() / p.z()); b(2) = std::max(b(2), p.x() / p.z());
    b(1) = std::min(b(1), p.y() / p.z()); b(3) = std::max(b(3), p.y() / p.z());
  }
  return b;
}

/// Paints `shape` (bounded by a circle of `outer_radius` in its plane) with grey level `ink`;
/// the bounding box is taken from `boundary_samples` points of that circle.
template <class Shape>
void paintCoverage(cv::Mat& canvas, const Shape& shape, double outer_radius, const Eigen::Matrix3d& H, double ink,
                   int ss, int boundary_samples = 128) {
  CV_Assert(canvas.type() == CV_32FC1);
  ss = std::max(1, ss);
  const Eigen::Matrix3d Hi = H.inverse();
  const Eigen::Vector4d bounds = homographyBounds(H, outer_radius, boundary_samples);
  const double x0 = bounds(0), y0 = bounds(1), x1 = bounds(2), y1 = bounds(3);
  const int c0 = std::max(0, static_cast<int>(std::floor(x0)) - 2);
  const int c1 = std::min(canvas.cols - 1, static_cast<int>(std::ceil(x1)) + 2);
  const int r0 = std::max(0, static_cast<int>(std::floor(y0)) - 2);
  const int r1 = std::min(canvas.rows - 1, static_cast<int>(std::ceil(y1)) + 2);
  const float inkf = static_cast<float>(ink);
  for (int v = r0; v <= r1; ++v) {
    float* row = canvas.ptr<float>(v);
    for (int u = c0; u <= c1; ++u) {
      const Eigen::Vector3d q = Hi * Eigen::Vector3d(u, v, 1.0);
      const double x = q.x() / q.z(), y = q.y() / q.z();
      // Jacobian of the image→plane map: the pixel's footprint in the plane.
      const double w2 = q.z() * q.z();
      const double jxu = (Hi(0, 0) * q.z() - q.x() * Hi(2, 0)) / w2, jyu = (Hi(1, 0) * q.z() - q.y() * Hi(2, 0)) / w2;
      const double jxv = (Hi(0, 1) * q.z() - q.x() * Hi(2, 1)) / w2, jyv = (Hi(1, 1) * q.z() - q.y() * Hi(2, 1)) / w2;
      const double footprint = 0.75 * (std::sqrt(jxu * jxu + jyu * jyu) + std::sqrt(jxv * jxv + jyv * jyv));
      double cover;
      if (shape.boundaryDistance(x, y) > footprint) {
        cover = shape.inside(x, y) ? 1.0 : 0.0;
      } else {
        // Sheared ("n-rooks") grid: ss² distinct columns and rows, so an edge along
        // a pixel axis is resolved in steps of 1/ss² instead of 1/ss.
        int hits = 0;
        for (int i = 0; i < ss; ++i) {
          for (int j = 0; j < ss; ++j) {
            const double du = (j + (i + 0.5) / ss) / ss - 0.5, dv = (i + (j + 0.5) / ss) / ss - 0.5;
            const Eigen::Vector3d s = Hi * Eigen::Vector3d(u + du, v + dv, 1.0);
            hits += shape.inside(s.x() / s.z(), s.y() / s.z());
          }
        }
        cover = static_cast<double>(hits) / (ss * ss);
      }
      if (cover > 0) row[u] = static_cast<float>(row[u] * (1.0 - cover) + inkf * cover);
    }
  }
}

}  // namespace stewart::vision::targets
