// The project's file loaders on fuzzed files: the dataset CSV (kinematics/dataset), the platform
// geometry YAML (kinematics/geometry_yaml), the target layout and the stereo rig (vision/stereo), the
// daemon configuration (daemon/config.cpp loadDaemonConfig).
// The first byte picks the loader; the rest is the file. Expected failures are ConfigError (or
// cv::Exception from OpenCV's FileStorage parser, which readStereoRig turns into ConfigError).
// Property: no crash, no sanitizer finding, no exception of another type.
#include "fuzz_input.hpp"

#include "daemon/config.hpp"
#include "common/config_error.hpp"
#include "kinematics/dataset.hpp"
#include "kinematics/geometry_yaml.hpp"
#include "common/yaml_util.hpp"
#include "vision/stereo/camera_model.hpp"
#include "vision/stereo/target_layout.hpp"

#include <opencv2/core.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // Unknown-key warnings are the loaders' normal answer to fuzzed keys: not printed a million times.
  static const bool quiet = (stewart::yaml::setWarningSink([](const std::string&) {}), true);
  (void)quiet;
  if (size < 1) return 0;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    switch (data[0] % 5) {
      case 0: stewart::parseDataset(text, "fuzz.csv"); break;
      case 1: stewart::parseGeometry(text, "fuzz.yaml"); break;
      case 2: stewart::vision::loadTargetLayoutString(text, "fuzz-layout.yaml"); break;
      case 3: {
        const stewart::fuzz::TempFile f(data + 1, size - 1, ".yaml");
        stewart::vision::readStereoRig(f.path());
        break;
      }
      default: {  // the daemon configuration (daemon/config.cpp), as stewart-calibd --config reads it
        const stewart::fuzz::TempFile f(data + 1, size - 1, "-rig.yaml");
        stewart::daemon::loadDaemonConfig(f.path());
      }
    }
  } catch (const stewart::ConfigError&) {
  }
  return 0;
}
