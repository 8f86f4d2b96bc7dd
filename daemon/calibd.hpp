// The body of stewart-calibd as a library function (daemon/README.md): command line, configuration, then
// the live daemon or the replay of logs. daemon/main.cpp runs it with the built-in stages; a test rig's
// daemon (tests/fixtures/) runs it with its own stages registered.
//   stewart-calibd --config FILE [--lcm-url URL] [--start] [--session DIR | --resume DIR] [--params FILE]
//   stewart-calibd --config FILE --replay LOG.lcm [LOG2.lcm …] --out DIR [--out-log OUT.lcm] [--resume]
// Exit codes: 0 stopped by SIGINT/SIGTERM (replay: every log OK), 1 LCM failed while running,
// 2 bad command line or configuration, 3 LCM could not be opened, 4 internal error, 5 a replayed log failed.
#pragma once

#include "daemon/stage_registry.hpp"

namespace stewart::daemon {

/// Runs stewart-calibd; returns its exit code. `stages`: measurement stages besides coded_targets.
int runCalibd(int argc, char** argv, const StageRegistry& stages = {});

}  // namespace stewart::daemon
