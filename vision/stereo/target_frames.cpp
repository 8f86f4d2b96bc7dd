#include "vision/stereo/target_frames.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <array>
#include <cmath>

namespace stewart::vision {

const char* toString(FrameStatus s) {
  switch (s) {
    case FrameStatus::Ok: return "ok";
    case FrameStatus::TooFewTargets: return "fewer than 3 targets, or the origin / x-axis target missing";
    case FrameStatus::Collinear: return "targets are collinear (no plane)";
    case FrameStatus::OriginOnXTarget: return "x-axis target coincides with the origin";
  }
  return "unknown";
}

bool fitPlane(const Eigen::Vector3d* pts, int n, PlaneFit& out, double min_planarity) {
  if (n < 3) return false;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int k = 0; k < n; ++k) c += pts[k];
  c /= n;
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  for (int k = 0; k < n; ++k) S += (pts[k] - c) * (pts[k] - c).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(S);
  const Eigen::Vector3d ev = es.eigenvalues().cwiseMax(0.0);  // ascending
  out.centroid = c;
  out.planarity = ev[2] > 0 ? std::sqrt(ev[1] / ev[2]) : 0.0;
  if (!(out.planarity >= min_planarity)) return false;
  Eigen::Vector3d nrm = es.eigenvectors().col(0).normalized();
  // Sign: the polygon of the points in their order runs counter-clockwise about +z.
  Eigen::Vector3d area = Eigen::Vector3d::Zero();
  for (int k = 0; k < n; ++k) area += (pts[k] - c).cross(pts[(k + 1) % n] - c);
  if (area.dot(nrm) < 0) nrm = -nrm;
  out.normal = nrm;
  out.rms_mm = std::sqrt(std::max(ev[0], 0.0) / n);
  return true;
}

bool fitCircle(const Eigen::Vector3d* pts, int n, const PlaneFit& plane, Eigen::Vector3d& centre, double& radius) {
  if (n < 3) return false;
  const Eigen::Vector3d& z = plane.normal;
  const Eigen::Vector3d u = (std::abs(z.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY())
                                .cross(z)
                                .normalized();
  const Eigen::Vector3d v = z.cross(u);
  // Kåsa fit: x² + y² + D x + E y + F = 0, least squares (normal equations, no allocation).
  Eigen::Matrix3d N = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  double scale = 0;
  for (int k = 0; k < n; ++k) scale += (pts[k] - plane.centroid).norm();
  scale = scale > 0 ? n / scale : 1.0;
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d d = (pts[k] - plane.centroid) * scale;
    const Eigen::Vector3d a(d.dot(u), d.dot(v), 1.0);
    N += a * a.transpose();
    b -= a * (a.x() * a.x() + a.y() * a.y());
  }
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(N);
  if (lu.rank() < 3) return false;
  const Eigen::Vector3d s = lu.solve(b);
  const double cx = -s[0] / 2, cy = -s[1] / 2, r2 = cx * cx + cy * cy - s[2];
  if (!(r2 > 0)) return false;
  centre = plane.centroid + (cx * u + cy * v) / scale;
  radius = std::sqrt(r2) / scale;
  return centre.allFinite();
}

FrameResult buildClusterFrame(const ClusterDef& def, const Eigen::Vector3d* pts, const bool* present) {
  FrameResult r;
  std::array<Eigen::Vector3d, kMaxClusterTargets> p;
  int n = 0;
  const int total = static_cast<int>(def.ids.size());
  for (int k = 0; k < total && n < kMaxClusterTargets; ++k)
    if (present[k]) p[static_cast<std::size_t>(n++)] = pts[k];
  const int ix = def.indexOf(def.x_toward_id);
  const int io = def.origin_id >= 0 ? def.indexOf(def.origin_id) : -1;
  if (n < 3 || ix < 0 || !present[ix] || (def.origin_id >= 0 && (io < 0 || !present[io]))) {
    r.status = FrameStatus::TooFewTargets;
    return r;
  }
  PlaneFit plane;
  if (!fitPlane(p.data(), n, plane)) {
    r.status = FrameStatus::Collinear;
    return r;
  }
  Eigen::Vector3d origin;
  if (io >= 0) {
    origin = pts[io];
  } else if (!fitCircle(p.data(), n, plane, origin, r.circle_radius_mm)) {
    r.status = FrameStatus::Collinear;
    return r;
  }
  const Eigen::Vector3d& z = plane.normal;
  Eigen::Vector3d x = pts[ix] - origin;
  x -= z * z.dot(x);
  if (x.norm() < 1e-6) {
    r.status = FrameStatus::OriginOnXTarget;
    return r;
  }
  x.normalize();
  r.T.linear().col(0) = x;
  r.T.linear().col(1) = z.cross(x);
  r.T.linear().col(2) = z;
  r.T.translation() = origin;
  return r;
}

}  // namespace stewart::vision
