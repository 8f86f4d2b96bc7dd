// A synthetic rig on LCM: the platform follows a smooth seeded trajectory
// about home; leg readings q = IK(pose) (Eq. 1) are published at legs_hz and
// stereo pairs of the dots (dot_rig.hpp) rendered at that pose at images_hz,
// with the true pose on a truth channel (measured_pose_t, STATUS_TRUTH). Used by
// the integration test, the benchmark and demos; optionally injects every kind
// of bad input of issue [D1] among the good messages.
#pragma once

#include "daemon/config.hpp"
#include "daemon/dot_rig.hpp"

#include <lcm/lcm-cpp.hpp>

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

namespace stewart::daemon {

struct SynthOptions {
  double images_hz = 20;
  double legs_hz = 200;
  double duration_s = 5;        ///< of good data (bad-input pauses come on top)
  std::uint64_t seed = 1;
  double amplitude_mm = 15;     ///< of the trajectory about home, per axis
  double amplitude_deg = 1.5;
  double period_s = 8;          ///< slowest component of the trajectory
  std::string format = "GRAY";  ///< GRAY, BGR, RGB, MJPEG (JPEG payload), PNG (PNG payload)
  int prerender = 0;            ///< >0: render this many pairs once and cycle (benchmark)
  bool bad_inputs = false;      ///< inject every bad input once, then continue with good data
  std::string truth_channel = "STEWART_SIM_TRUTH";
  bool quiet = false;
};

struct SynthStats {
  std::int64_t pairs = 0, legs = 0, bad = 0;
  double achieved_hz = 0;
};

/// The trajectory: bb_T_aa at time t (s since start).
Pose synthPose(const Pose& home, const SynthOptions& o, double t);

/// Publishes until duration_s is over or `stop` becomes true; leg readings go
/// to `legs_lcm` when given (cfg.legs_lcm_url), else to `lcm`.
SynthStats runSynthPublisher(const DaemonConfig& cfg, const SynthOptions& o, lcm::LCM& lcm,
                             const std::atomic<bool>& stop, lcm::LCM* legs_lcm = nullptr);

}  // namespace stewart::daemon
