// `stewart`: the command line over kinematics/ and vision/.
#include "common.hpp"

#include "common/config_error.hpp"
#include "common/exit_codes.hpp"

#include <iostream>

int main(int argc, char** argv) {
  namespace exit_code = stewart::exit_code;
  CLI::App app{"stewart: Stewart platform kinematics and calibration tools (stewart-calib)"};
  app.require_subcommand(1);
  stewart::cli::registerIk(app);
  stewart::cli::registerFk(app);
  stewart::cli::registerSchedule(app);
  stewart::cli::registerIdentify(app);
  stewart::cli::registerEvaluate(app);
  stewart::cli::registerSimulate(app);
  stewart::cli::registerTargets(app);
  stewart::cli::registerStereoCalibrate(app);
  stewart::cli::registerStereoMeasure(app);
  stewart::cli::registerMetrology(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help / --version exit 0; every parse error is "bad input", not CLI11's own codes (104, 106, …).
    return app.exit(e) == 0 ? exit_code::kOk : exit_code::kBadInput;
  } catch (const stewart::cli::Exit& e) {
    if (!e.message.empty()) std::cerr << "stewart: error: " << e.message << "\n";
    return e.code;
  } catch (const stewart::ConfigError& e) {
    std::cerr << "stewart: error: " << e.what() << "\n";
    return exit_code::kBadInput;
  } catch (const std::exception& e) {
    std::cerr << "stewart: internal error: " << e.what() << "\n";
    return exit_code::kInternal;
  }
  return exit_code::kOk;
}
