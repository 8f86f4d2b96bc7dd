#include "vision/stereo/cluster_registration.hpp"

#include "kinematics/small_math.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>

#include <cmath>
#include <sstream>

namespace stewart::vision {

const char* toString(RegistrationStatus s) {
  switch (s) {
    case RegistrationStatus::Ok: return "ok";
    case RegistrationStatus::TooFewTargets: return "fewer than 3 targets of the cluster triangulated";
    case RegistrationStatus::Collinear: return "visible targets are collinear";
    case RegistrationStatus::OutlierUnresolved: return "registration residual above the threshold with only 3 targets";
  }
  return "unknown";
}

ClusterSurvey nominalSurvey(const ClusterDef& def) {
  ClusterSurvey s;
  s.def = def;
  s.local = def.nominal;
  s.std_mm.assign(def.ids.size(), 0.0);
  return s;
}

namespace {

const TriangulatedPoint* find(const std::vector<TriangulatedPoint>& pts, int id) {
  for (const auto& p : pts)
    if (p.id == id) return &p;
  return nullptr;
}


}  // namespace

SurveyResult surveyCluster(const ClusterDef& def, const std::vector<std::vector<TriangulatedPoint>>& frames) {
  SurveyResult r;
  r.survey.def = def;
  const std::size_t n = def.ids.size();
  std::vector<Eigen::Vector3d> sum(n, Eigen::Vector3d::Zero()), pts(n);
  std::vector<double> sq(n, 0.0);
  std::array<bool, kMaxClusterTargets> all;
  all.fill(true);
  for (const auto& f : frames) {
    bool complete = true;
    for (std::size_t k = 0; k < n; ++k) {
      const TriangulatedPoint* p = find(f, def.ids[k]);
      complete = complete && p && p->ok();
      if (complete) pts[k] = p->X;
    }
    if (!complete) {
      ++r.frames_skipped;
      continue;
    }
    const FrameResult fr = buildClusterFrame(def, pts.data(), all.data());
    if (!fr.ok()) {
      ++r.frames_skipped;
      continue;
    }
    const Eigen::Isometry3d inv = fr.T.inverse();
    for (std::size_t k = 0; k < n; ++k) {
      const Eigen::Vector3d l = inv * pts[k];
      sum[k] += l;
      sq[k] += l.squaredNorm();
    }
    ++r.survey.frames;
  }
  if (r.survey.frames == 0) {
    r.reason = "cluster {" + def.name + "}: no frame with all its targets triangulated (" +
               std::to_string(frames.size()) + " frames)";
    return r;
  }
  const double m = r.survey.frames;
  r.survey.local.resize(n);
  r.survey.std_mm.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    r.survey.local[k] = sum[k] / m;
    r.survey.std_mm[k] = std::sqrt(std::max(0.0, sq[k] / m - r.survey.local[k].squaredNorm()));
  }
  // Re-express in the frame the rule builds from the averaged coordinates.
  const FrameResult fr = buildClusterFrame(def, r.survey.local.data(), all.data());
  if (!fr.ok()) {
    r.reason = "cluster {" + def.name + "}: averaged survey: " + toString(fr.status);
    return r;
  }
  const Eigen::Isometry3d inv = fr.T.inverse();
  for (auto& l : r.survey.local) l = inv * l;
  r.ok = true;
  return r;
}

ClusterPose registerCluster(const ClusterSurvey& s, const std::vector<TriangulatedPoint>& points,
                            const RegistrationOptions& o) {
  ClusterPose cp;
  std::array<Eigen::Vector3d, kMaxClusterTargets> src, dst;
  std::array<const TriangulatedPoint*, kMaxClusterTargets> tp{};
  std::array<double, kMaxClusterTargets> w{};
  std::array<bool, kMaxClusterTargets> use{};
  int n = 0;
  for (std::size_t k = 0; k < s.def.ids.size() && n < kMaxClusterTargets; ++k) {
    const TriangulatedPoint* p = find(points, s.def.ids[k]);
    if (!p || !p->ok()) continue;
    src[static_cast<std::size_t>(n)] = s.local[k];
    dst[static_cast<std::size_t>(n)] = p->X;
    tp[static_cast<std::size_t>(n)] = p;
    const double var = p->covariance.trace() / 3.0;
    w[static_cast<std::size_t>(n)] = var > 0 ? 1.0 / var : 1.0;
    use[static_cast<std::size_t>(n)] = true;
    ++n;
  }
  cp.visible = n;
  int used = n;
  int rejected = 0;
  while (true) {
    if (used < 3) {
      cp.status = RegistrationStatus::TooFewTargets;
      return cp;
    }
    // Weighted centroids and cross-covariance (Kabsch).
    double W = 0;
    Eigen::Vector3d cs = Eigen::Vector3d::Zero(), cd = Eigen::Vector3d::Zero();
    for (int k = 0; k < n; ++k)
      if (use[static_cast<std::size_t>(k)]) {
        const auto i = static_cast<std::size_t>(k);
        W += w[i];
        cs += w[i] * src[i];
        cd += w[i] * dst[i];
      }
    cs /= W;
    cd /= W;
    Eigen::Matrix3d H = Eigen::Matrix3d::Zero(), S = Eigen::Matrix3d::Zero();
    for (int k = 0; k < n; ++k)
      if (use[static_cast<std::size_t>(k)]) {
        const auto i = static_cast<std::size_t>(k);
        H += w[i] * (src[i] - cs) * (dst[i] - cd).transpose();
        S += (src[i] - cs) * (src[i] - cs).transpose();
      }
    const Eigen::JacobiSVD<Eigen::Matrix3d> ss(S);
    const Eigen::Vector3d sv = ss.singularValues();
    if (!(sv[0] > 0) || std::sqrt(sv[1] / sv[0]) < o.min_planarity) {
      cp.status = RegistrationStatus::Collinear;
      return cp;
    }
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
    D(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;
    const Eigen::Matrix3d R = svd.matrixV() * D * svd.matrixU().transpose();
    const Eigen::Vector3d t = cd - R * cs;
    // Residuals; drop the worst one above the threshold while more than 3 remain.
    int worst = -1;
    double worst_r = 0;
    for (int k = 0; k < n; ++k)
      if (use[static_cast<std::size_t>(k)]) {
        const auto i = static_cast<std::size_t>(k);
        const double rr = (R * src[i] + t - dst[i]).norm();
        if (rr > worst_r) worst_r = rr, worst = k;
      }
    if (worst_r > o.max_residual_mm) {
      if (used <= 3) {
        cp.status = RegistrationStatus::OutlierUnresolved;
        return cp;
      }
      use[static_cast<std::size_t>(worst)] = false;
      cp.rejected_ids[static_cast<std::size_t>(rejected++)] = tp[static_cast<std::size_t>(worst)]->id;
      --used;
      continue;
    }
    // Kabsch weights each point by a scalar; the triangulated points' errors are
    // anisotropic (depth ≈ 3–4× lateral), so refine with the full covariances:
    // Gauss–Newton on Σ rᵢᵀ Cᵢ⁻¹ rᵢ over the left perturbation ξ = (ρ, φ),
    // rᵢ = mᵢ − qᵢ, qᵢ = R sᵢ + t, ∂qᵢ/∂ξ = [I, −[qᵢ]×].
    Eigen::Matrix3d Rg = R;
    Eigen::Vector3d tg = t;
    Mat6 info = Mat6::Zero();
    for (int it = 0; it < o.refine_iterations + 1; ++it) {
      info.setZero();
      Vec6 g = Vec6::Zero();
      for (int k = 0; k < n; ++k)
        if (use[static_cast<std::size_t>(k)]) {
          const auto i = static_cast<std::size_t>(k);
          const Eigen::Vector3d q = Rg * src[i] + tg;
          Eigen::Matrix<double, 3, 6> J;
          J << Eigen::Matrix3d::Identity(), -skew(q);
          const Eigen::Matrix3d Ci = tp[i]->covariance.inverse();
          info += J.transpose() * Ci * J;
          g += J.transpose() * Ci * (dst[i] - q);
        }
      if (it == o.refine_iterations) break;  // last pass: information at the solution
      const Vec6 d = info.ldlt().solve(g);
      if (!d.allFinite()) break;
      const double ang = d.tail<3>().norm();
      const Eigen::Matrix3d dR =
          ang > 0 ? Eigen::AngleAxisd(ang, d.tail<3>() / ang).toRotationMatrix() : Eigen::Matrix3d::Identity();
      Rg = dR * Rg;
      tg = dR * tg + d.head<3>();
    }
    double ss_g = 0;
    for (int k = 0; k < n; ++k)
      if (use[static_cast<std::size_t>(k)]) {
        const auto i = static_cast<std::size_t>(k);
        ss_g += (Rg * src[i] + tg - dst[i]).squaredNorm();
      }
    cp.T.linear() = Rg;
    cp.T.translation() = tg;
    cp.used = used;
    cp.rms_mm = std::sqrt(ss_g / used);
    cp.covariance = info.inverse();
    cp.status = RegistrationStatus::Ok;
    return cp;
  }
}

std::string surveyToYaml(const ClusterSurvey& s) {
  std::ostringstream os;
  os.precision(6);
  os << std::fixed;
  os << s.def.name << ":  # surveyed over " << s.frames << " frames\n";
  os << "  origin: " << (s.def.origin_id < 0 ? std::string("circle") : std::to_string(s.def.origin_id)) << "\n";
  os << "  x_toward: " << s.def.x_toward_id << "\n  targets:\n";
  for (std::size_t k = 0; k < s.def.ids.size(); ++k)
    os << "    - {id: " << s.def.ids[k] << ", mm: [" << s.local[k].x() << ", " << s.local[k].y() << ", "
       << s.local[k].z() << "]}  # scatter " << s.std_mm[k] << " mm\n";
  return os.str();
}

}  // namespace stewart::vision
