#include "common.hpp"

#include "common/atomic_file.hpp"
#include "common/config_error.hpp"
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
    throw Exit{exit_code::kBadInput, std::string(e.what())};
  }
}

Pose poseFromCli(const std::vector<double>& v, const char* what) {
  if (v.size() != 6) throw Exit{exit_code::kBadInput, std::string(what) + ": expected 6 numbers X Y Z ALPHA BETA GAMMA (mm, deg)"};
  for (double x : v)
    if (!std::isfinite(x)) throw Exit{exit_code::kBadInput, std::string(what) + ": values must be finite numbers"};
  return Pose{Vec3(v[0], v[1], v[2]), Vec3(v[3], v[4], v[5]) * (M_PI / 180.0)};
}

void addRangeOptions(CLI::App& app, std::vector<double>& p, std::vector<double>& o) {
  app.add_option("--position-range", p, "±X ±Y ±Z (mm) about home")->expected(3)->capture_default_str();
  app.add_option("--orientation-range-deg", o, "±ALPHA ±BETA ±GAMMA (deg) about home")->expected(3)->capture_default_str();
}

void writeOutput(const std::string& path, const std::string& content) {
  const std::string err = writeFileAtomically(path, content);
  if (!err.empty()) throw Exit{exit_code::kFailed, err};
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
