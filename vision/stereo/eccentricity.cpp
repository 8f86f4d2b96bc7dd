#include "vision/stereo/eccentricity.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <cmath>

namespace stewart::vision {

Eigen::Vector3d ellipseCentreRay(const Eigen::Vector3d& X, const Eigen::Vector3d& n, double rho) {
  return X - (rho * rho / X.z()) * (Eigen::Vector3d::UnitZ() - n.z() * n);
}

Vec2 eccentricityPx(const CameraIntrinsics& cam, const Eigen::Vector3d& X, const Eigen::Vector3d& n, double rho) {
  // Undistorted image ellipse of the circle: conic C = H⁻ᵀ·diag(1, 1, −ρ²)·H⁻¹, H = [e1 e2 X].
  const Eigen::Vector3d e1 = n.unitOrthogonal(), e2 = n.cross(e1);
  Eigen::Matrix3d H;
  H << e1, e2, X;
  const Eigen::Matrix3d Hi = H.inverse();
  const Eigen::Matrix3d C = Hi.transpose() * Eigen::Vector3d(1.0, 1.0, -rho * rho).asDiagonal() * Hi;
  const Eigen::Vector3d cr = ellipseCentreRay(X, n, rho);
  const Vec2 c = cr.head<2>() / cr.z();
  // (p − c)ᵀ·M·(p − c) = 1 with M = C₂₂ / (cᵀC₂₂c − C₃₃) (the conic's linear part is −C₂₂·c at its centre).
  const Eigen::Matrix2d C22 = C.topLeftCorner<2, 2>();
  const double k = c.dot(C22 * c) - C(2, 2);
  const Eigen::Matrix2d M = C22 / k;
  const Eigen::LLT<Eigen::Matrix2d> llt(M.inverse());
  if (llt.info() != Eigen::Success) return projectPoint(cam, cr) - projectPoint(cam, X);
  const Eigen::Matrix2d L = llt.matrixL();  // L·Lᵀ = M⁻¹: c + L·(cos θ, sin θ) runs along the ellipse
  // The dot is fitted in the distorted image, where it is an ellipse only to first order: the
  // distortion's curvature shifts it by ½⟨δᵀ∇²D δ⟩ over the edge (~0.001 px here). The mean of
  // the distorted edge points, equally spaced in θ, is that centre (odd orders cancel).
  constexpr int kSamples = 8;
  Vec2 sum = Vec2::Zero();
  for (int i = 0; i < kSamples; ++i) {
    const double t = 6.283185307179586 * i / kSamples;
    sum += normalisedToPixel(cam, c + L * Vec2(std::cos(t), std::sin(t)));
  }
  return sum / kSamples - projectPoint(cam, X);
}

namespace {

// Unit normal of the plane through the cluster's triangulated targets; false
// when fewer than 3 or (nearly) collinear.
bool clusterNormal(const ClusterDef& c, const std::vector<TriangulatedPoint>& pts, Eigen::Vector3d& n) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int k = 0;
  for (const auto& p : pts)
    if (p.ok() && c.indexOf(p.id) >= 0) {
      sum += p.X;
      ++k;
    }
  if (k < 3) return false;
  const Eigen::Vector3d mean = sum / k;
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  for (const auto& p : pts)
    if (p.ok() && c.indexOf(p.id) >= 0) S += (p.X - mean) * (p.X - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(S);
  if (!(es.eigenvalues()(1) > 1e-6 * es.eigenvalues()(2))) return false;  // collinear
  n = es.eigenvectors().col(0);
  return true;
}

}  // namespace

void triangulateTargets(const StereoRig& rig, const TargetLayout& layout, const Detections& left,
                        const Detections& right, const TriangulationOptions& o, EccentricityWork& work,
                        std::vector<TriangulatedPoint>& out) {
  triangulate(rig, left, right, o, out);
  const double rho = 0.5 * layout.dot_diameter_mm;
  if (!o.correct_eccentricity || !(rho > 0)) return;
  const ClusterDef* clusters[3] = {&layout.bb, &layout.aa, &layout.ee};
  Eigen::Vector3d normal[3];
  bool has[3];
  bool any = false;
  for (int c = 0; c < 3; ++c) any |= has[c] = clusterNormal(*clusters[c], out, normal[c]);
  if (!any) return;
  work.left.assign(left.begin(), left.end());
  work.right.assign(right.begin(), right.end());
  bool moved = false;
  for (const auto& p : out) {
    if (!p.ok()) continue;
    int c = 0;
    while (c < 3 && clusters[c]->indexOf(p.id) < 0) ++c;
    if (c == 3 || !has[c]) continue;
    const Eigen::Vector3d Xr = rig.R * p.X + rig.T, nr = rig.R * normal[c];
    for (auto& d : work.left)
      if (d.id == p.id && d.has_ellipse) {
        d.centre = d.ellipse_centre - eccentricityPx(rig.left, p.X, normal[c], rho);
        d.covariance = d.ellipse_covariance;
        moved = true;
      }
    for (auto& d : work.right)
      if (d.id == p.id && d.has_ellipse) {
        d.centre = d.ellipse_centre - eccentricityPx(rig.right, Xr, nr, rho);
        d.covariance = d.ellipse_covariance;
        moved = true;
      }
  }
  if (moved) triangulate(rig, work.left, work.right, o, out);
}

}  // namespace stewart::vision
