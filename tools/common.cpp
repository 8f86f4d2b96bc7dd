#include "common.hpp"

#include "kinematics/atomic_file.hpp"
#include "kinematics/config_error.hpp"
#include "kinematics/geometry_yaml.hpp"

#include <cmath>
#include <cstdlib>
#include <unistd.h>

namespace stewart::cli {

std::string configDir() {
  if (const char* env = std::getenv("STEWART_CONFIG_DIR")) return env;
  return STEWART_CONFIG_DIR;
}

std::string defaultPlatformPath() { return configDir() + "/platforms/reference.yaml"; }

CLI::Option* addPlatformOption(CLI::App& app, std::string& path) {
  path = defaultPlatformPath();
  return app.add_option("--platform", path, "Platform geometry YAML (default: the reference platform)")
      ->capture_default_str();
}

Geometry loadPlatform(const std::string& path) {
  try {
    return loadGeometry(path);
  } catch (const ConfigError& e) {
    throw Exit{2, std::string(e.what())};
  }
}

Pose poseFromCli(const std::vector<double>& v, const char* what) {
  if (v.size() != 6) throw Exit{2, std::string(what) + ": expected 6 numbers X Y Z ALPHA BETA GAMMA (mm, deg)"};
  for (double x : v)
    if (!std::isfinite(x)) throw Exit{2, std::string(what) + ": values must be finite numbers"};
  return Pose{Vec3(v[0], v[1], v[2]), Vec3(v[3], v[4], v[5]) * (M_PI / 180.0)};
}

nlohmann::json toJson(const Pose& p) {
  return {{"t_mm", {p.t[0], p.t[1], p.t[2]}},
          {"angles_deg", {rad2deg(p.angles[0]), rad2deg(p.angles[1]), rad2deg(p.angles[2])}}};
}

nlohmann::json toJson(const ErrorStats& s) {
  return {{"n", s.n},          {"mean_mm", s.mean_mm},   {"max_mm", s.max_mm}, {"rms_mm", s.rms_mm},
          {"mean_deg", s.mean_deg}, {"max_deg", s.max_deg}, {"rms_deg", s.rms_deg}};
}

nlohmann::json paramsToJson(const Vec42& z) {
  nlohmann::json j = nlohmann::json::object();
  for (int k = 0; k < kParams; ++k) j[parameterName(k)] = z[k];
  return j;
}

nlohmann::json parameterOrder() {
  nlohmann::json j = nlohmann::json::array();
  for (int k = 0; k < kParams; ++k) j.push_back(parameterName(k));
  return j;
}

nlohmann::json historyToJson(const IdentificationSummary& s) {
  nlohmann::json h = nlohmann::json::array();
  for (const auto& r : s.history)
    h.push_back({{"iteration", r.iteration},
                 {"residual_norm", r.residual_norm},
                 {"mean_position_mm", r.mean_position_mm},
                 {"max_position_mm", r.max_position_mm},
                 {"mean_orientation_deg", r.mean_orientation_deg},
                 {"max_orientation_deg", r.max_orientation_deg},
                 {"step_norm_mm", r.step_norm_mm},
                 {"poses_used", r.poses_used}});
  return h;
}

nlohmann::json toJson(const IdentificationSummary& s) {
  nlohmann::json j{{"converged", s.converged},
                   {"termination", s.termination},
                   {"iterations", s.iterations},
                   {"dimensionless", s.dimensionless},
                   {"r_a_mm", s.r_a},
                   {"n_poses", s.n_poses},
                   {"rank", s.rank},
                   {"condition_number", s.condition_number},
                   {"residual_history", historyToJson(s)},
                   {"identified_params", paramsToJson(s.delta_zeta)},
                   {"parameter_order", parameterOrder()},
                   {"excluded", s.excluded}};
  if (s.has_std_dev) j["std_dev_mm"] = paramsToJson(s.std_dev);
  std::vector<double> sv(s.singular_values.data(), s.singular_values.data() + s.singular_values.size());
  j["singular_values"] = sv;
  return j;
}

void writeOutput(const std::string& path, const std::string& content) {
  const std::string err = writeFileAtomically(path, content);
  if (!err.empty()) throw Exit{1, err};
}

std::vector<PoseError> sampleErrors(const Geometry& g, const std::vector<Sample>& samples, int& failures) {
  std::vector<PoseError> e;
  FkWorkspace ws;
  failures = 0;
  for (const Sample& s : samples) {
    const FkResult r = forwardKinematics(g, s.q, s.measured, ws);
    if (!r.ok()) {
      ++failures;
      continue;
    }
    e.push_back(poseError(s.measured, r.pose));
  }
  return e;
}

}  // namespace stewart::cli
