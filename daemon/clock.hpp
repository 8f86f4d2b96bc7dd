// The daemon's two clocks, in microseconds.
#pragma once

#include <chrono>
#include <cstdint>

namespace stewart::daemon {

/// Steady-clock microseconds (latencies, link ages).
inline std::int64_t steadyMicros() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}
/// Wall-clock microseconds since the epoch (message utimes).
inline std::int64_t wallMicros() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace stewart::daemon
