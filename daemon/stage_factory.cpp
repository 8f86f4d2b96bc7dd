#include "daemon/stage_factory.hpp"

#include "daemon/coded_target_stage.hpp"
#include "vision/stereo/camera_model.hpp"
#include "vision/stereo/target_layout.hpp"

#include <filesystem>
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
    CodedTargetStageConfig c;
    c.bb_T_ee_path = cfg.measurement.coded_targets.bb_T_ee_path;
    c.bb_T_ee_frames = cfg.measurement.coded_targets.bb_T_ee_frames;
    c.polarity = *vision::targets::parsePolarity(cfg.measurement.coded_targets.polarity);
    c.reference_window = cfg.measurement.coded_targets.reference_window;
    c.threshold_offset = cfg.measurement.coded_targets.threshold_offset;
    c.min_dot_diameter_px = cfg.measurement.coded_targets.min_dot_diameter_px;
    c.parallel_cameras = cfg.measurement.coded_targets.parallel_cameras;
    c.tracking_redetect_every = cfg.measurement.coded_targets.tracking_redetect_every;
    if (!c.bb_T_ee_path && !session.dir.empty()) {
      const std::string kept = sessionBbTeePath(session.dir);
      if (session.resume && fs::exists(kept)) c.bb_T_ee_path = kept;  // measured before the restart
      else c.bb_T_ee_save_path = kept;
    }
    if (c.bb_T_ee_path) (void)vision::loadBbTee(*c.bb_T_ee_path);  // fail at start-up, not in a worker
    return [rig, layout, c] { return std::make_unique<CodedTargetStage>(rig, layout, c); };
  }
  // loadDaemonConfig() refuses other names and sets `registered` for the registered ones: a programming error.
  throw std::logic_error("makeStageFactory: unknown measurement stage '" + cfg.measurement.stage + "'");
}

}  // namespace stewart::daemon
