// Ellipses of imaged dots: the ellipse-normalised frame, a direct least-squares
// fit to sub-pixel edge points, and bilinear grey-level sampling.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <optional>
#include <vector>

namespace stewart::vision::targets {

/// Ellipse: centre, semi-axes a ≥ b (px) and the angle θ of the major axis
/// (rad, from image x toward image y). The ellipse-normalised frame maps the
/// unit circle onto it: p = centre + A·u with A = R(θ)·diag(a, b).
struct Ellipse {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double a = 1, b = 1, theta = 0;

  Eigen::Matrix2d A() const;
  Eigen::Vector2d toImage(const Eigen::Vector2d& u) const { return centre + A() * u; }
};

struct EllipseFit {
  bool ok = false;
  Ellipse ellipse;
  double rms_residual = 0;  ///< RMS geometric distance of the points to the ellipse (px, first-order)
};

/// Eigen-decomposition of the symmetric 2×2 matrix [a b; b c] in closed form:
/// eigenvalues lo ≤ hi and the angle (rad, in (−π/2, π/2]) of hi's eigenvector;
/// lo's is at angle ± π/2.
struct SymmetricEigen2 {
  double lo = 0, hi = 0, angle = 0;
  /// The angle of lo's eigenvector, in (−π/2, π/2].
  double loAngle() const { return angle > 0 ? angle - 1.5707963267948966 : angle + 1.5707963267948966; }
};
SymmetricEigen2 symmetricEigen2(double a, double b, double c);

/// Direct least-squares ellipse fit (Fitzgibbon, Pilu & Fisher 1999, in the
/// numerically stable form of Halíř & Flusser 1998) on normalised coordinates.
EllipseFit fitEllipse(const std::vector<Eigen::Vector2d>& points);

/// Bilinear interpolation of an 8-bit grey image at (x, y) (OpenCV pixel-centre
/// convention); coordinates are clamped to the image.
inline float sampleBilinear(const cv::Mat& g, double x, double y) {
  x = std::min(std::max(x, 0.0), g.cols - 1.001);
  y = std::min(std::max(y, 0.0), g.rows - 1.001);
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const float fx = static_cast<float>(x - x0), fy = static_cast<float>(y - y0);
  const unsigned char* p = g.ptr<unsigned char>(y0) + x0;
  const unsigned char* q = p + g.step[0];
  const float top = p[0] + fx * (p[1] - p[0]);
  const float bot = q[0] + fx * (q[1] - q[0]);
  return top + fy * (bot - top);
}

}  // namespace stewart::vision::targets
