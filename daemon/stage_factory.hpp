// Picks the measurement stage named by measurement.stage in the config: coded_targets, or a registered
// stage (daemon/stage_registry.hpp) whose reader made the factory when the config was loaded.
#pragma once

#include "daemon/config.hpp"
#include "daemon/measurement_stage.hpp"

namespace stewart::daemon {

/// The calibration session the stages measure for: what a stage learns once
/// (bb_T_ee, Eq. 15, when no survey file is configured) is kept in its directory
/// and read back on --resume, so that a restarted daemon measures at once.
struct StageSession {
  std::string dir;      ///< empty: nothing is kept
  bool resume = false;  ///< read what the session kept
};

/// The session file of the online bb_T_ee: DIR/bb_T_ee.yaml.
std::string sessionBbTeePath(const std::string& session_dir);

StageFactory makeStageFactory(const DaemonConfig& cfg, const StageSession& session = {});

}  // namespace stewart::daemon
