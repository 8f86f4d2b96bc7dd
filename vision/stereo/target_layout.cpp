#include "vision/stereo/target_layout.hpp"

#include "common/yaml_util.hpp"
#include "vision/stereo/target_frames.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <set>

namespace stewart::vision {

int ClusterDef::indexOf(int id) const {
  for (std::size_t k = 0; k < ids.size(); ++k)
    if (ids[k] == id) return static_cast<int>(k);
  return -1;
}

namespace {

int integerOf(const yaml::Ctx& c) {
  const double v = c.number();
  if (v != std::floor(v) || v < 0 || v > 1e6) c.fail("expected a non-negative integer target ID");
  return static_cast<int>(v);
}

Eigen::Isometry3d transformOf(const yaml::Ctx& c) {
  Pose p;
  if (c.has("t_mm")) p.t = c.child("t_mm").vec3();
  if (c.has("angles_deg")) p.angles = c.child("angles_deg").vec3() * (M_PI / 180.0);
  return toIsometry(p);
}

ClusterDef clusterOf(const yaml::Ctx& c, const std::string& name) {
  ClusterDef d;
  d.name = name;
  const yaml::Ctx targets = c.child("targets");
  if (!targets.node.IsSequence()) targets.fail("expected a list of {id: N, mm: [x, y, z]}");
  if (targets.node.size() < 3 || targets.node.size() > static_cast<std::size_t>(kMaxClusterTargets))
    targets.fail("a cluster needs 3 to " + std::to_string(kMaxClusterTargets) + " targets, got " +
                 std::to_string(targets.node.size()));
  for (std::size_t i = 0; i < targets.node.size(); ++i) {
    const yaml::Ctx t = targets.at(i);
    const int id = integerOf(t.child("id"));
    if (d.indexOf(id) >= 0) t.child("id").fail("target " + std::to_string(id) + " listed twice");
    d.ids.push_back(id);
    d.nominal.push_back(t.child("mm").vec3());
  }
  const yaml::Ctx o = c.child("origin");
  if (o.node.IsScalar() && o.node.Scalar() == "circle") {
    d.origin_id = -1;
  } else {
    d.origin_id = integerOf(o);
    if (d.indexOf(d.origin_id) < 0) o.fail("origin target " + std::to_string(d.origin_id) + " is not in this cluster");
  }
  const yaml::Ctx x = c.child("x_toward");
  d.x_toward_id = integerOf(x);
  if (d.indexOf(d.x_toward_id) < 0) x.fail("x-axis target " + std::to_string(d.x_toward_id) + " is not in this cluster");
  // The nominal coordinates must be expressed in the frame the rule builds.
  std::array<bool, kMaxClusterTargets> all;
  all.fill(true);
  const FrameResult f = buildClusterFrame(d, d.nominal.data(), all.data());
  if (!f.ok()) targets.fail(std::string("nominal positions: ") + toString(f.status) + " — fix the coordinates");
  const double dt = f.T.translation().norm();
  const double dr = (f.T.linear() - Eigen::Matrix3d::Identity()).norm();
  if (dt > 1e-3 || dr > 1e-6)
    targets.fail("nominal positions are not in the frame the construction builds (origin off by " +
                 std::to_string(dt) + " mm, axes off by " + std::to_string(dr) +
                 ") — list the targets counter-clockwise about +z, with the origin and x target as the rule says");
  return d;
}

TargetLayout layoutOf(const yaml::Ctx& top) {
  TargetLayout l;
  if (top.has("name")) l.name = top.child("name").string();
  if (top.has("scheme")) {
    const yaml::Ctx s = top.child("scheme");
    const std::string v = s.string();
    if (v == "schneider")
      l.family = TargetFamily::RingCodeSchneider;
    else if (v == "cctdecode")
      l.family = TargetFamily::RingCodeCctDecode;
    else if (v == "apriltag36h11")
      l.family = TargetFamily::AprilTag36h11;
    else
      s.fail("unknown scheme '" + v + "' — use schneider, cctdecode or apriltag36h11");
  }
  if (top.has("bits")) {
    const yaml::Ctx b = top.child("bits");
    const double n = b.number();
    if (n != std::floor(n) || n < 8 || n > 16 || static_cast<int>(n) % 2)
      b.fail("ring-code segments N must be 8, 10, 12, 14 or 16");
    l.bits = static_cast<int>(n);
  }
  l.dot_diameter_mm = top.numberOr("dot_diameter_mm", 0);
  const yaml::Ctx c = top.child("clusters");
  l.bb = clusterOf(c.child("bb"), "bb");
  l.aa = clusterOf(c.child("aa"), "aa");
  l.ee = clusterOf(c.child("ee"), "ee");
  std::set<int> seen;
  for (const ClusterDef* d : {&l.bb, &l.aa, &l.ee})
    for (int id : d->ids)
      if (!seen.insert(id).second)
        c.child(d->name).fail("target " + std::to_string(id) + " belongs to more than one cluster");
  if (top.has("transforms")) {
    const yaml::Ctx t = top.child("transforms");
    if (t.has("B_T_bb")) l.B_T_bb = transformOf(t.child("B_T_bb"));
    if (t.has("A_T_aa")) l.A_T_aa = transformOf(t.child("A_T_aa"));
  }
  return l;
}

}  // namespace

namespace {
TargetLayout checkedLayout(const yaml::Ctx& top) {
  TargetLayout l = layoutOf(top);
  yaml::warnKeys(top);
  return l;
}
}  // namespace

TargetLayout loadTargetLayout(const std::string& path) { return checkedLayout(yaml::loadFile(path)); }
TargetLayout loadTargetLayoutString(const std::string& text, const std::string& name) {
  return checkedLayout(yaml::loadString(text, name));
}

}  // namespace stewart::vision
