#include "vision/stereo/metrology.hpp"

#include <cmath>
#include <cstdio>

namespace stewart::vision {

SinglePointAccuracy singlePointAccuracy(const std::vector<Eigen::Vector3d>& m) {
  SinglePointAccuracy a;
  a.n = static_cast<int>(m.size());
  if (m.empty()) {
    a.warning = "no measurements";
    return a;
  }
  for (const auto& p : m) a.mean += p;
  a.mean /= a.n;
  Eigen::Vector3d var = Eigen::Vector3d::Zero();
  double ss = 0;
  for (const auto& p : m) {
    const Eigen::Vector3d d = p - a.mean;
    a.max_deviation_mm = std::max(a.max_deviation_mm, d.norm());
    ss += d.squaredNorm();
    var += d.cwiseAbs2();
  }
  a.rms_deviation_mm = std::sqrt(ss / a.n);
  if (a.n > 1) a.std_mm = (var / (a.n - 1)).cwiseSqrt();
  if (a.n != kAsmeSinglePointMeasurements)
    a.warning = "ASME B89.4.22 asks for " + std::to_string(kAsmeSinglePointMeasurements) + " measurements, got " +
                std::to_string(a.n);
  return a;
}

std::vector<Eigen::Vector3d> targetSeries(const std::vector<std::vector<TriangulatedPoint>>& frames, int id,
                                          int* missing) {
  std::vector<Eigen::Vector3d> s;
  int miss = 0;
  for (const auto& f : frames) {
    bool found = false;
    for (const auto& p : f)
      if (p.id == id && p.ok()) {
        s.push_back(p.X);
        found = true;
        break;
      }
    miss += !found;
  }
  if (missing) *missing = miss;
  return s;
}

RepeatabilityReport repeatabilityOf(const std::vector<Pose>& poses) {
  RepeatabilityReport rep;
  rep.r = repeatability(poses);
  for (const Pose& p : poses) rep.deviations.push_back(poseError(p, rep.r.mean));
  if (rep.r.n != kRepeatabilityMeasurements)
    rep.warning = "the paper's procedure uses " + std::to_string(kRepeatabilityMeasurements) + " measurements, got " +
                  std::to_string(rep.r.n);
  return rep;
}

std::string formatTable2(const std::vector<Pose>& poses, const RepeatabilityReport& rep) {
  std::string s;
  char buf[256];
  std::snprintf(buf, sizeof buf, "%3s %12s %12s %12s %10s %10s %10s %10s %10s\n", "No.", "x (mm)", "y (mm)", "z (mm)",
                "alpha(deg)", "beta(deg)", "gamma(deg)", "dP (um)", "dPhi (\")");
  s += buf;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const Pose& p = poses[i];
    std::snprintf(buf, sizeof buf, "%3zu %12.4f %12.4f %12.4f %10.5f %10.5f %10.5f %10.3f %10.3f\n", i + 1, p.t[0],
                  p.t[1], p.t[2], rad2deg(p.angles[0]), rad2deg(p.angles[1]), rad2deg(p.angles[2]),
                  rep.deviations[i].dP * 1e3, rad2deg(rep.deviations[i].dPhi) * 3600);
    s += buf;
  }
  const Pose& m = rep.r.mean;
  std::snprintf(buf, sizeof buf, "%3s %12.4f %12.4f %12.4f %10.5f %10.5f %10.5f\n", "avg", m.t[0], m.t[1], m.t[2],
                rad2deg(m.angles[0]), rad2deg(m.angles[1]), rad2deg(m.angles[2]));
  s += buf;
  std::snprintf(buf, sizeof buf, "repeatability (Eq. 20, largest from the mean): dP = %.3f um, dPhi = %.3f\"\n",
                rep.r.max_dP_mm * 1e3, rad2deg(rep.r.max_dPhi_rad) * 3600);
  s += buf;
  if (!rep.warning.empty()) s += "warning: " + rep.warning + "\n";
  return s;
}

std::string formatSinglePoint(const std::vector<Eigen::Vector3d>& m, const SinglePointAccuracy& a, int id) {
  std::string s;
  char buf[200];
  std::snprintf(buf, sizeof buf, "single-point accuracy (ASME B89.4.22), target %d\n%3s %14s %14s %14s %12s\n", id,
                "No.", "x (mm)", "y (mm)", "z (mm)", "dev (um)");
  s += buf;
  for (std::size_t i = 0; i < m.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%3zu %14.5f %14.5f %14.5f %12.3f\n", i + 1, m[i].x(), m[i].y(), m[i].z(),
                  (m[i] - a.mean).norm() * 1e3);
    s += buf;
  }
  std::snprintf(buf, sizeof buf,
                "mean [%.5f, %.5f, %.5f] mm; std per axis [%.2f, %.2f, %.2f] um\n"
                "accuracy (largest deviation from the mean): %.3f um over %d measurements\n",
                a.mean.x(), a.mean.y(), a.mean.z(), a.std_mm.x() * 1e3, a.std_mm.y() * 1e3, a.std_mm.z() * 1e3,
                a.max_deviation_mm * 1e3, a.n);
  s += buf;
  if (!a.warning.empty()) s += "warning: " + a.warning + "\n";
  return s;
}

ScaleBarCheck scaleBarCheck(const std::vector<std::vector<TriangulatedPoint>>& frames, int id_a, int id_b,
                            double length_mm) {
  ScaleBarCheck c;
  c.nominal_mm = length_mm;
  std::vector<double> d;
  for (const auto& f : frames) {
    const TriangulatedPoint *a = nullptr, *b = nullptr;
    for (const auto& p : f) {
      if (p.id == id_a && p.ok()) a = &p;
      if (p.id == id_b && p.ok()) b = &p;
    }
    if (!a || !b) {
      ++c.missing;
      continue;
    }
    d.push_back((a->X - b->X).norm());
  }
  c.n = static_cast<int>(d.size());
  if (d.empty()) return c;
  for (double x : d) c.mean_mm += x;
  c.mean_mm /= c.n;
  for (double x : d) {
    c.std_mm += (x - c.mean_mm) * (x - c.mean_mm);
    c.max_abs_error_mm = std::max(c.max_abs_error_mm, std::abs(x - length_mm));
  }
  c.std_mm = c.n > 1 ? std::sqrt(c.std_mm / (c.n - 1)) : 0.0;
  c.mean_error_mm = c.mean_mm - length_mm;
  return c;
}

}  // namespace stewart::vision
