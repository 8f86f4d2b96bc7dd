#include "daemon/stage_factory.hpp"

#include "daemon/coded_target_stage.hpp"
#include "vision/stereo/camera_model.hpp"
#include "vision/stereo/target_layout.hpp"

#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>

namespace fs = std::filesystem;

namespace stewart::daemon {

std::string sessionBbTeePath(const std::string& session_dir) { return session_dir + "/bb_T_ee.yaml"; }

StageFactory makeStageFactory(const DaemonConfig& cfg, const StageSession& session) {
  if (cfg.measurement.registered) return cfg.measurement.registered;  // made by its reader (stage_registry.hpp)
  if (cfg.measurement.stage == "coded_targets") {
    // Read once at start-up (ConfigError with file:line:key on malformed files).
    const vision::StereoRig rig = vision::readStereoRig(*cfg.stereo_calibration_path);
    const vision::TargetLayout layout = vision::loadTargetLayout(*cfg.target_layout_path);
    const CodedTargetsConfig& ct = cfg.measurement.coded_targets;
    vision::StereoPoseOptions options = ct.pose;
    std::optional<std::string> save;
    if (!options.bb_T_ee_path && !session.dir.empty()) {
      const std::string kept = sessionBbTeePath(session.dir);
      if (session.resume && fs::exists(kept)) options.bb_T_ee_path = kept;  // measured before the restart
      else save = kept;
    }
    // One constant model for every worker's stage (reads bb_T_ee at start-up, not in a worker).
    const auto model = std::make_shared<const vision::StereoPoseModel>(vision::makeStereoPoseModel(rig, layout, options));
    return [model, parallel = ct.parallel_cameras, save] {
      return std::make_unique<CodedTargetStage>(model, parallel, save);
    };
  }
  // loadDaemonConfig() refuses other names and sets `registered` for the registered ones: a programming error.
  throw std::logic_error("makeStageFactory: unknown measurement stage '" + cfg.measurement.stage + "'");
}

}  // namespace stewart::daemon
