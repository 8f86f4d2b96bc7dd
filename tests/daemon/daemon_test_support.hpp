// Shared pieces of the daemon tests: the shipped configuration on memq, a calibration
// setup from it, and a fresh temporary directory.
#pragma once

#include "daemon/calibration_loop.hpp"
#include "daemon/config.hpp"
#include "kinematics/schedule_io.hpp"

#include <filesystem>
#include <string>

namespace stewart::daemon::test {

/// config/rig.yaml with LCM on memq://.
inline DaemonConfig memqConfig() {
  DaemonConfig cfg = loadDaemonConfig(std::string(STEWART_SOURCE_DIR) + "/config/rig.yaml");
  cfg.lcm_url = "memq://";
  return cfg;
}

/// A calibration setup of `cfg`'s platform and channels; with `quick_schedule` the
/// quick schedule (not started), else none (replay of logs without a schedule).
inline CalibrationSetup setupOf(const DaemonConfig& cfg, bool quick_schedule = false) {
  CalibrationSetup s;
  s.channels = cfg.channels;
  s.nominal = cfg.platform;
  s.current = cfg.platform;
  s.config = cfg.calibration;
  s.config.autostart = false;
  if (quick_schedule) {
    s.schedule_path = std::string(STEWART_SOURCE_DIR) + "/config/schedules/quick.yaml";
    s.schedule = loadSchedule(s.schedule_path);
  }
  return s;
}

/// /tmp/stewart-test-NAME, empty.
inline std::filesystem::path freshTempDir(const std::string& name) {
  const std::filesystem::path d = std::filesystem::temp_directory_path() / ("stewart-test-" + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

}  // namespace stewart::daemon::test
