// stewart-command: sends one operator command to stewart-calibd (stewart.command_t on the command
// channel of rig.yaml) and prints the schedule status that follows — the console of a bring-up
// (docs/bringup.md): `stewart-command --config rig.yaml continue` after checking a move in
// WAITING_CONFIRM (`--confirm-each`); `stewart-command --config rig.yaml status --until WAITING_CONFIRM`
// sends nothing and waits for that state (scripts of a bring-up). Exit codes: common/exit_codes.hpp (0 sent and answered,
// 1 no status within --wait, 2 bad command line or configuration, 3 LCM could not be opened).
#include "common/config_error.hpp"
#include "common/exit_codes.hpp"
#include "common/rig_wiring.hpp"
#include "common/yaml_util.hpp"

#include <stewart/command_t.hpp>
#include <stewart/schedule_status_t.hpp>

#include <CLI/CLI.hpp>
#include <lcm/lcm-cpp.hpp>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

namespace {

using stewart::command_t;

const std::map<std::string, std::int8_t> kCommands{
    {"start", command_t::COMMAND_START},       {"abort", command_t::COMMAND_ABORT},
    {"reset", command_t::COMMAND_RESET},       {"identify-now", command_t::COMMAND_IDENTIFY_NOW},
    {"skip", command_t::COMMAND_SKIP_POSE},    {"continue", command_t::COMMAND_CONTINUE}};

std::int64_t nowMicros() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

/// The first schedule status received after the command was sent (its utime is the daemon's clock —
/// the cameras' — not comparable with ours), or the first in one of `until`'s states.
struct StatusWait {
  std::vector<std::string> until;
  bool seen = false;
  stewart::schedule_status_t last;
  void onStatus(const lcm::ReceiveBuffer*, const std::string&, const stewart::schedule_status_t* m) {
    if (seen) return;
    last = *m;
    seen = until.empty() || std::find(until.begin(), until.end(), m->state_name) != until.end();
  }
};

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ",") + x;
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  namespace ec = stewart::exit_code;
  CLI::App app{"stewart-command: send one command to stewart-calibd and print the schedule status that follows.\n"
               "Exit codes: 0 sent (and a status received), 1 no status within --wait, 2 bad command line or\n"
               "configuration, 3 LCM could not be opened."};
  std::string config, url, command, argument, sender;
  std::vector<std::string> until;
  double wait_s = 3;
  app.add_option("--config", config, "rig.yaml: lcm_url and channels.command / schedule_status")->required();
  app.add_option("--lcm-url", url, "LCM URL; overrides lcm_url of the config");
  app.add_option("COMMAND", command, "start | continue | skip | abort | reset | identify-now, or status (send nothing)")
      ->required()
      ->check(CLI::IsMember({"start", "continue", "skip", "abort", "reset", "identify-now", "status"}));
  app.add_option("ARGUMENT", argument, "optional: the reason of an abort, …");
  app.add_option("--sender", sender, "who sends it (the daemon logs it; default stewart-command@HOST)");
  app.add_option("--until", until, "wait for a status in one of these states (e.g. WAITING_CONFIRM,DONE,ABORTED)")
      ->delimiter(',');
  app.add_option("--wait", wait_s, "seconds to wait for the daemon's next schedule status (0: do not wait)")
      ->check(CLI::Range(0.0, 600.0));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? ec::kOk : ec::kBadInput;
  }
  stewart::RigWiring wiring;
  try {
    wiring = stewart::readRigWiring(stewart::yaml::loadFile(config));
  } catch (const stewart::ConfigError& e) {
    std::fprintf(stderr, "stewart-command: configuration: %s\n", e.what());
    return ec::kBadInput;
  }
  if (!url.empty()) wiring.lcm_url = url;
  if (sender.empty()) {
    char host[256] = "?";
    gethostname(host, sizeof host - 1);
    sender = std::string("stewart-command@") + host;
  }
  lcm::LCM lcm(wiring.lcm_url);
  if (!lcm.good()) {
    std::fprintf(stderr, "stewart-command: cannot open LCM '%s': check the URL (udpm: the multicast route), or run "
                         "inside scripts/netns-run\n", wiring.lcm_url.c_str());
    return ec::kLcmUnavailable;
  }
  StatusWait w;
  w.until = until;
  lcm.subscribe(wiring.channels.schedule_status, &StatusWait::onStatus, &w);
  if (command != "status") {
    command_t m;
    m.utime = nowMicros();
    m.command = kCommands.at(command);
    m.argument = argument;
    m.sender = sender;
    if (lcm.publish(wiring.channels.command, &m) != 0) {
      std::fprintf(stderr, "stewart-command: publishing on %s failed\n", wiring.channels.command.c_str());
      return ec::kFailed;
    }
    std::printf("sent %s to %s on %s\n", command.c_str(), wiring.channels.command.c_str(), wiring.lcm_url.c_str());
  }
  if (wait_s <= 0 && command != "status") return ec::kOk;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(wait_s);
  while (!w.seen && std::chrono::steady_clock::now() < end) lcm.handleTimeout(100);
  if (!w.seen) {
    if (until.empty() || !w.last.state_name.size())
      std::fprintf(stderr, "stewart-command: no schedule status on %s within %.1f s: is stewart-calibd running with a "
                           "schedule on this URL?\n", wiring.channels.schedule_status.c_str(), wait_s);
    else
      std::fprintf(stderr, "stewart-command: no status in %s within %.1f s (last: %s %s)\n", join(until).c_str(),
                   wait_s, w.last.state_name.c_str(), w.last.message.c_str());
    return ec::kFailed;
  }
  const std::string where =
      w.last.index >= 0 ? " (pose " + std::to_string(w.last.index + 1) + " of " + std::to_string(w.last.total) + ")" : "";
  std::printf("status: %s%s %s\n", w.last.state_name.c_str(), where.c_str(), w.last.message.c_str());
  return ec::kOk;
}
