// Shared pieces of the `stewart` command line: platform loading, pose
// parsing, JSON conversion and output files.
#pragma once

#include "common/exit_codes.hpp"
#include "common/kinematics_json.hpp"
#include "kinematics/accuracy.hpp"
#include "kinematics/geometry.hpp"
#include "kinematics/identification.hpp"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace stewart::cli {

/// Thrown by a subcommand to end the program with a message and exit code
/// (common/exit_codes.hpp: exit_code::kFailed, the computation failed; kBadInput, bad input or configuration).
struct Exit {
  int code;
  std::string message;
};

/// config/ of the source tree (STEWART_CONFIG_DIR overrides).
std::string configDir();
std::string defaultPlatformPath();

/// Adds --platform FILE (default: the reference platform).
CLI::Option* addPlatformOption(CLI::App& app, std::string& path);

/// Adds --position-range X Y Z (mm) and --orientation-range-deg A B G (deg), the box about home.
void addRangeOptions(CLI::App& app, std::vector<double>& position_mm, std::vector<double>& orientation_deg);
/// Loads a geometry; configuration errors become Exit{2}.
Geometry loadPlatform(const std::string& path);

/// [x, y, z (mm), α, β, γ (deg)] → Pose; rejects non-finite values (Exit{2}).
Pose poseFromCli(const std::vector<double>& v, const char* what);

// JSON of the kinematics results: common/kinematics_json.hpp (shared with the daemon's session report).
using json::historyToJson;
using json::parameterOrder;
using json::paramsToJson;
using json::toJson;

/// dP, dΦ of each sample: FK of its legs with `g` (from the measured pose) vs the
/// measured pose; samples whose FK fails are counted in `failures` and left out.
std::vector<PoseError> sampleErrors(const Geometry& g, const std::vector<Sample>& samples, int& failures);

/// Writes atomically or throws Exit{1} naming the file.
void writeOutput(const std::string& path, const std::string& content);

/// Registration of the subcommands (one file each).
void registerIk(CLI::App& app);
void registerFk(CLI::App& app);
void registerSchedule(CLI::App& app);
void registerIdentify(CLI::App& app);
void registerEvaluate(CLI::App& app);
void registerSimulate(CLI::App& app);
void registerTargets(CLI::App& app);
// [V2] stereo and metrology (tools/stereo_common.hpp)
void registerStereoCalibrate(CLI::App& app);
void registerStereoMeasure(CLI::App& app);
void registerMetrology(CLI::App& app);

}  // namespace stewart::cli
