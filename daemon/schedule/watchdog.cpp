#include "daemon/schedule/watchdog.hpp"

#include <algorithm>
#include <cstdio>

namespace stewart::daemon {

namespace {
std::string silence(const char* what, std::int64_t silent_us, std::int64_t limit_us, const char* todo) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "watchdog: no %s for %.2f s while driving the platform (limit %.2f s) — %s", what,
                silent_us * 1e-6, limit_us * 1e-6, todo);
  return buf;
}
}  // namespace

std::string Watchdog::checkLegs(std::int64_t now, bool driving) {
  if (!driving) {
    armed_at_ = -1;
    return {};
  }
  if (armed_at_ < 0) armed_at_ = now;
  if (opt_.legs_silent_us <= 0) return {};
  const std::int64_t since = std::max(last_legs_, armed_at_);
  const std::int64_t silent = now - since;
  if (silent <= opt_.legs_silent_us) return {};
  return silence("leg readings", silent, opt_.legs_silent_us,
                 "check the controller and the legs channel, then RESET and START (or --resume)");
}

std::string Watchdog::checkCameras(std::int64_t silent_us, bool driving) const {
  if (!driving || opt_.cameras_silent_us <= 0 || silent_us <= opt_.cameras_silent_us) return {};
  return silence("stereo pairs", silent_us, opt_.cameras_silent_us,
                 "the platform is not being watched: check the cameras, then RESET and START (or --resume)");
}

}  // namespace stewart::daemon
