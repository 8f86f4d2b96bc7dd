// Measurement stages stewart-calibd does not build in (a test rig's stand-in, tests/fixtures/): each is
// registered by the name `measurement.stage` selects, with a reader of its own section measurement.NAME.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>

namespace stewart::yaml {
struct Ctx;
}

namespace stewart::daemon {

struct DaemonConfig;
class MeasurementStage;  // daemon/measurement_stage.hpp (vision types): not needed to hold a factory

/// Makes one stage per worker.
using StageFactory = std::function<std::unique_ptr<MeasurementStage>()>;

/// Reads the section measurement.NAME (the keys it looks at count as known, the others are remarked as
/// unknown) with the configuration read before it (platform, input size, measurement.min_targets …) and
/// returns the factory of the workers' stages; throws ConfigError (file:line: key: what) on a bad section.
using StageReader = std::function<StageFactory(const yaml::Ctx& section, const DaemonConfig& cfg)>;
using StageRegistry = std::map<std::string, StageReader>;

}  // namespace stewart::daemon
