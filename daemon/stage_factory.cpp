#include "daemon/stage_factory.hpp"

#include "daemon/dot_stage.hpp"

#include <stdexcept>

namespace stewart::daemon {

StageFactory makeStageFactory(const DaemonConfig& cfg) {
  if (cfg.measurement.stage == "dots") {
    return [cfg] {
      return std::make_unique<DotStage>(cfg.measurement.dots, cfg.measurement, cfg.platform.home, cfg.width, cfg.height);
    };
  }
  // loadDaemonConfig() refuses other names, so this is a programming error.
  throw std::logic_error("makeStageFactory: unknown measurement stage '" + cfg.measurement.stage + "'");
}

}  // namespace stewart::daemon
