// Picks the measurement stage named by measurement.stage in the config. The
// coded-target stage of [V1]/[V2] is added here when it is merged.
#pragma once

#include "daemon/config.hpp"
#include "daemon/measurement_stage.hpp"

namespace stewart::daemon {

StageFactory makeStageFactory(const DaemonConfig& cfg);

}  // namespace stewart::daemon
