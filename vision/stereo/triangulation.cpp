#include "vision/stereo/triangulation.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/SVD>

namespace stewart::vision {

const char* toString(PointStatus s) {
  switch (s) {
    case PointStatus::Ok: return "ok";
    case PointStatus::LeftOnly: return "seen by the left camera only";
    case PointStatus::RightOnly: return "seen by the right camera only";
    case PointStatus::DuplicateId: return "ID detected more than once in one image";
    case PointStatus::OutsideModel: return "centre outside the calibrated field (undistortion failed)";
    case PointStatus::BehindCamera: return "triangulated point not in front of both cameras";
    case PointStatus::ResidualTooLarge: return "reprojection residual above the threshold (mismatch or bad centre)";
  }
  return "unknown";
}

namespace {

// Whitening matrix L with LᵀL = C⁻¹ (so ‖L r‖² is the Mahalanobis norm).
Mat2 whitening(const Mat2& C) {
  const Mat2 info = C.inverse();
  Eigen::LLT<Mat2> llt(info);
  if (llt.info() != Eigen::Success || !info.allFinite()) return Mat2::Identity();
  return llt.matrixU();
}

}  // namespace

TriangulatedPoint triangulatePoint(const StereoRig& rig, const Vec2& lp, const Mat2& lc, const Vec2& rp,
                                   const Mat2& rc, const TriangulationOptions& o) {
  TriangulatedPoint p;
  p.left_px = lp;
  p.right_px = rp;
  Vec2 xl, xr;
  if (!pixelToNormalised(rig.left, lp, xl) || !pixelToNormalised(rig.right, rp, xr)) {
    p.status = PointStatus::OutsideModel;
    return p;
  }
  // Linear triangulation (DLT) with P_l = [I | 0], P_r = [R | T] on normalised coordinates.
  Eigen::Matrix<double, 3, 4> Pl = Eigen::Matrix<double, 3, 4>::Zero(), Pr;
  Pl.leftCols<3>().setIdentity();
  Pr << rig.R, rig.T;
  Eigen::Matrix4d A;
  A.row(0) = xl.x() * Pl.row(2) - Pl.row(0);
  A.row(1) = xl.y() * Pl.row(2) - Pl.row(1);
  A.row(2) = xr.x() * Pr.row(2) - Pr.row(0);
  A.row(3) = xr.y() * Pr.row(2) - Pr.row(1);
  for (int i = 0; i < 4; ++i) A.row(i).normalize();
  const Eigen::JacobiSVD<Eigen::Matrix4d> svd(A, Eigen::ComputeFullV);
  const Eigen::Vector4d h = svd.matrixV().col(3);
  Eigen::Vector3d X = h.head<3>() / h[3];
  if (!X.allFinite() || X.z() <= 0 || (rig.R * X + rig.T).z() <= 0) {
    p.status = PointStatus::BehindCamera;
    return p;
  }
  // Gauss–Newton on the whitened reprojection residuals of both images.
  const Mat2 Wl = whitening(lc), Wr = whitening(rc);
  Eigen::Matrix3d H;
  Eigen::Matrix<double, 2, 3> Jl, Jr;
  for (int it = 0; it < o.max_iterations; ++it) {
    const Eigen::Vector3d Xr = rig.R * X + rig.T;
    if (X.z() <= 0 || Xr.z() <= 0) break;
    const Vec2 el = projectPoint(rig.left, X, &Jl) - lp;
    const Vec2 er = projectPoint(rig.right, Xr, &Jr) - rp;
    const Eigen::Matrix<double, 2, 3> Al = Wl * Jl, Ar = Wr * Jr * rig.R;
    H = Al.transpose() * Al + Ar.transpose() * Ar;
    const Eigen::Vector3d g = Al.transpose() * (Wl * el) + Ar.transpose() * (Wr * er);
    const Eigen::Vector3d step = H.ldlt().solve(-g);
    if (!step.allFinite()) break;
    X += step;
    if (step.norm() < 1e-9) break;
  }
  const Eigen::Vector3d Xr = rig.R * X + rig.T;
  if (X.z() <= 0 || Xr.z() <= 0) {
    p.status = PointStatus::BehindCamera;
    return p;
  }
  p.residual_left = projectPoint(rig.left, X, &Jl) - lp;
  p.residual_right = projectPoint(rig.right, Xr, &Jr) - rp;
  const Eigen::Matrix<double, 2, 3> Al = Wl * Jl, Ar = Wr * Jr * rig.R;
  H = Al.transpose() * Al + Ar.transpose() * Ar;
  p.X = X;
  p.covariance = H.inverse();
  if (p.residual_left.norm() > o.max_residual_px || p.residual_right.norm() > o.max_residual_px)
    p.status = PointStatus::ResidualTooLarge;
  return p;
}

void triangulate(const StereoRig& rig, const Detections& left, const Detections& right, const TriangulationOptions& o,
                 std::vector<TriangulatedPoint>& out) {
  out.clear();
  auto count = [](const Detections& d, int id) {
    int n = 0;
    for (const auto& t : d) n += t.id == id;
    return n;
  };
  for (const TargetDetection& l : left) {
    bool done = false;
    for (const auto& q : out) done = done || q.id == l.id;
    if (done) continue;  // duplicate, already reported
    TriangulatedPoint p;
    p.id = l.id;
    p.left_px = l.centre;
    const int nl = count(left, l.id), nr = count(right, l.id);
    if (nl > 1 || nr > 1) {
      p.status = PointStatus::DuplicateId;
    } else if (nr == 0) {
      p.status = PointStatus::LeftOnly;
    } else {
      for (const TargetDetection& r : right)
        if (r.id == l.id) {
          p = triangulatePoint(rig, l.centre, l.covariance, r.centre, r.covariance, o);
          p.id = l.id;
        }
    }
    out.push_back(p);
  }
  for (const TargetDetection& r : right) {
    if (count(left, r.id) > 0) continue;
    bool done = false;
    for (const auto& q : out) done = done || q.id == r.id;
    if (done) continue;
    TriangulatedPoint p;
    p.id = r.id;
    p.right_px = r.centre;
    p.status = count(right, r.id) > 1 ? PointStatus::DuplicateId : PointStatus::RightOnly;
    out.push_back(p);
  }
}

}  // namespace stewart::vision
