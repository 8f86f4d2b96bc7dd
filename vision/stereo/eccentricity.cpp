#include "vision/stereo/eccentricity.hpp"

#include <Eigen/Eigenvalues>

namespace stewart::vision {

Eigen::Vector3d ellipseCentreRay(const Eigen::Vector3d& X, const Eigen::Vector3d& n, double rho) {
  return X - (rho * rho / X.z()) * (Eigen::Vector3d::UnitZ() - n.z() * n);
}

Vec2 eccentricityPx(const CameraIntrinsics& cam, const Eigen::Vector3d& X, const Eigen::Vector3d& n, double rho) {
  return projectPoint(cam, ellipseCentreRay(X, n, rho)) - projectPoint(cam, X);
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
