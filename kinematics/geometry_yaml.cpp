#include "kinematics/geometry_yaml.hpp"

#include "common/atomic_file.hpp"
#include "common/yaml_util.hpp"

#include <cmath>
#include <iomanip>
#include <sstream>

namespace stewart {

namespace {

std::array<Vec3, kLegs> sixPoints(const yaml::Ctx& c) {
  if (!c.node.IsSequence()) c.fail("expected a list of six [x, y, z] points");
  if (c.node.size() != kLegs)
    c.fail("expected six [x, y, z] points (one per leg), got " + std::to_string(c.node.size()));
  std::array<Vec3, kLegs> p;
  for (int i = 0; i < kLegs; ++i) p[i] = c.at(i).vec3();
  return p;
}

}  // namespace

Geometry geometryFromYaml(const yaml::Ctx& top) {
  Geometry g;
  if (top.has("name")) g.name = top.child("name").string();
  g.B = sixPoints(top.child("base_joints_mm"));
  g.A = sixPoints(top.child("platform_joints_mm"));
  const yaml::Ctx s = top.child("initial_offsets_mm");
  const auto S = s.numbers(kLegs);
  for (int i = 0; i < kLegs; ++i) {
    if (!(S[i] > 0)) s.at(i).fail("initial offset must be > 0 mm");
    g.S[i] = S[i];
  }
  if (top.has("actuator_scale")) {  // k_i: leg length = S_i + q_i·(1 + k_i)
    const yaml::Ctx ks = top.child("actuator_scale");
    const auto K = ks.numbers(kLegs);
    for (int i = 0; i < kLegs; ++i) {
      if (!(std::abs(K[i]) < 0.5)) ks.at(i).fail("actuator scale factor must be within (-0.5, 0.5), e.g. 0.002 for +0.2 %");
      g.k[i] = K[i];
    }
  }
  if (top.has("home")) {
    const yaml::Ctx h = top.child("home");
    g.home.t = h.child("t_mm").vec3();
    if (h.has("angles_deg")) g.home.angles = h.child("angles_deg").vec3() * (M_PI / 180.0);
  }
  if (top.has("limits")) {
    const yaml::Ctx l = top.child("limits");
    if (l.has("stroke_mm")) {
      const yaml::Ctx st = l.child("stroke_mm");
      const auto v = st.numbers(2);
      if (v[0] >= v[1]) st.fail("stroke [min, max] needs min < max");
      g.limits.q_min = v[0];
      g.limits.q_max = v[1];
    }
    auto cone = [&](const char* key, std::optional<double>& out) {
      if (!l.has(key)) return;
      const yaml::Ctx c = l.child(key);
      const double d = c.number();
      if (!(d > 0 && d < 180)) c.fail("cone angle must be in (0, 180) degrees");
      out = d * M_PI / 180.0;
    };
    cone("base_joint_cone_deg", g.limits.base_joint_cone);
    cone("platform_joint_cone_deg", g.limits.platform_joint_cone);
    if (l.has("leg_diameter_mm")) {
      const yaml::Ctx c = l.child("leg_diameter_mm");
      if (!(c.number() >= 0)) c.fail("leg diameter must be >= 0 mm");
      g.limits.leg_diameter = c.number();
    }
  }
  if (top.has("joint_axes")) {
    const yaml::Ctx ax = top.child("joint_axes");
    auto axes = [&](const char* key, std::array<Vec3, kLegs>& out) {
      if (!ax.has(key)) return;
      const yaml::Ctx c = ax.child(key);
      out = sixPoints(c);
      for (int i = 0; i < kLegs; ++i) {
        if (out[i].norm() < 1e-9) c.at(i).fail("joint axis must not be zero");
        out[i].normalize();
      }
    };
    axes("base", g.base_axis);
    axes("platform", g.platform_axis);
  }
  const std::string problem = g.validate();
  if (!problem.empty()) top.fail("invalid geometry: " + problem);
  return g;
}

namespace {

/// A geometry document on its own: unknown and duplicate keys are warned (metadata: is free-form;
/// truth: is the section of a stewart-sim truth file, which is loadable as a platform — its keys are
/// loadTruth's).
Geometry fromCtx(const yaml::Ctx& top) {
  Geometry g = geometryFromYaml(top);
  yaml::warnKeys(top, {"metadata", "truth"});
  return g;
}

void emitVec(YAML::Emitter& e, const Vec3& v) {
  e << YAML::Flow << YAML::BeginSeq << v[0] << v[1] << v[2] << YAML::EndSeq;
}

}  // namespace

Geometry loadGeometry(const std::string& path) { return fromCtx(yaml::loadFile(path)); }

Geometry parseGeometry(const std::string& text, const std::string& name) {
  return fromCtx(yaml::loadString(text, name));
}

std::string geometryToYaml(const Geometry& g, const std::map<std::string, std::string>& metadata) {
  YAML::Emitter e;
  e.SetDoublePrecision(17);
  e << YAML::BeginMap;
  e << YAML::Key << "name" << YAML::Value << g.name;
  e << YAML::Key << "base_joints_mm" << YAML::Value << YAML::BeginSeq;
  for (const Vec3& b : g.B) emitVec(e, b);
  e << YAML::EndSeq;
  e << YAML::Key << "platform_joints_mm" << YAML::Value << YAML::BeginSeq;
  for (const Vec3& a : g.A) emitVec(e, a);
  e << YAML::EndSeq;
  e << YAML::Key << "initial_offsets_mm" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (double s : g.S) e << s;
  e << YAML::EndSeq;
  if (g.hasActuatorScale()) {
    e << YAML::Key << "actuator_scale" << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (double v : g.k) e << v;
    e << YAML::EndSeq;
  }
  e << YAML::Key << "home" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "t_mm" << YAML::Value;
  emitVec(e, g.home.t);
  e << YAML::Key << "angles_deg" << YAML::Value;
  emitVec(e, g.home.angles * (180.0 / M_PI));
  e << YAML::EndMap;
  const Limits& l = g.limits;
  if (l.q_min || l.q_max || l.base_joint_cone || l.platform_joint_cone || l.leg_diameter) {
    e << YAML::Key << "limits" << YAML::Value << YAML::BeginMap;
    if (l.q_min && l.q_max)
      e << YAML::Key << "stroke_mm" << YAML::Value << YAML::Flow << YAML::BeginSeq << *l.q_min << *l.q_max
        << YAML::EndSeq;
    if (l.base_joint_cone) e << YAML::Key << "base_joint_cone_deg" << YAML::Value << *l.base_joint_cone * 180.0 / M_PI;
    if (l.platform_joint_cone)
      e << YAML::Key << "platform_joint_cone_deg" << YAML::Value << *l.platform_joint_cone * 180.0 / M_PI;
    if (l.leg_diameter) e << YAML::Key << "leg_diameter_mm" << YAML::Value << *l.leg_diameter;
    e << YAML::EndMap;
  }
  bool default_axes = true;
  for (int i = 0; i < kLegs; ++i)
    default_axes = default_axes && g.base_axis[i] == Vec3::UnitZ() && g.platform_axis[i] == -Vec3::UnitZ();
  if (!default_axes) {
    e << YAML::Key << "joint_axes" << YAML::Value << YAML::BeginMap;
    e << YAML::Key << "base" << YAML::Value << YAML::BeginSeq;
    for (const Vec3& a : g.base_axis) emitVec(e, a);
    e << YAML::EndSeq << YAML::Key << "platform" << YAML::Value << YAML::BeginSeq;
    for (const Vec3& a : g.platform_axis) emitVec(e, a);
    e << YAML::EndSeq << YAML::EndMap;
  }
  if (!metadata.empty()) {
    e << YAML::Key << "metadata" << YAML::Value << YAML::BeginMap;
    for (const auto& [k, v] : metadata) e << YAML::Key << k << YAML::Value << v;
    e << YAML::EndMap;
  }
  e << YAML::EndMap;
  std::string out = "# stewart-calib platform geometry (mm; angles in degrees where the key says _deg)\n";
  out += e.c_str();
  out += "\n";
  return out;
}

std::string saveGeometry(const std::string& path, const Geometry& g,
                         const std::map<std::string, std::string>& metadata) {
  return writeFileAtomically(path, geometryToYaml(g, metadata));
}

}  // namespace stewart
