// What the calibration side of stewart-calibd tells the world, as domain values:
// pose requests, the schedule status and the kinematic parameters it holds.
// The wire (daemon/wire.hpp) makes LCM messages of them; the loop and the
// capture modes never see LCM.
#pragma once

#include "daemon/schedule/capture_mode.hpp"
#include "kinematics/accuracy.hpp"
#include "kinematics/geometry.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace stewart::daemon {

/// The next pose of the schedule, for the controller.
struct PoseRequest {
  std::int64_t utime = 0;
  std::string calibration_id;
  PoseTarget target;
  double leg_tolerance_mm = 0;  ///< the legs count as arrived within this of target.q_expected
};

/// Where the schedule is (1 Hz and on every transition).
struct ScheduleReport {
  std::int64_t utime = 0;
  std::string calibration_id;
  ScheduleState state = ScheduleState::Idle;
  bool passive = false;
  int index = -1;  ///< the pose being driven to, or -1
  int total = 0, captured_calibration = 0, captured_validation = 0, skipped = 0;
  std::string message;
};

/// The figures of the identification that gave a parameter set.
struct IdentificationFigures {
  bool has_std_dev = false;
  Vec42 std_dev = Vec42::Zero();                         ///< of the 42 parameters (mm)
  LegVector actuator_scale_std_dev = LegVector::Zero();  ///< of the k_i (paper+scale), else 0
  int n_poses = 0, n_validation = 0, iterations = 0;
  double condition_number = 0;
  AccuracyTable validation;  ///< Table 4 on the held-out poses
};

/// The parameters the daemon holds (latched: again on every status period).
struct ParameterSet {
  std::int64_t utime = 0;
  std::string calibration_id;  ///< the session that identified them, the file they came from, or "" (nominal)
  bool identified = false;
  std::string model;           ///< "paper", "paper+scale", or "" for nominal parameters
  Geometry geometry;
  Vec42 delta_zeta = Vec42::Zero();  ///< geometry − nominal, Eq. 11 order
  bool has_figures = false;          ///< identified by this daemon: `figures` hold
  IdentificationFigures figures;
};

/// Where the calibration side's messages go (the wire, or a test).
class CalibrationOutput {
 public:
  virtual ~CalibrationOutput() = default;
  virtual void poseRequest(const PoseRequest& m) = 0;
  virtual void scheduleStatus(const ScheduleReport& m) = 0;
  virtual void parameters(const ParameterSet& m) = 0;
};

/// Where encoded messages go: bytes on a channel at a utime (a live LCM, an LCM log, nowhere).
class MessageOut {
 public:
  virtual ~MessageOut() = default;
  virtual void publish(const std::string& channel, const std::vector<std::uint8_t>& bytes, std::int64_t utime) = 0;

  /// Any lcm-gen message type (getEncodedSize / encode).
  template <class Msg>
  void send(const std::string& channel, const Msg& m, std::int64_t utime) {
    std::vector<std::uint8_t> b(static_cast<std::size_t>(m.getEncodedSize()));
    m.encode(b.data(), 0, static_cast<int>(b.size()));
    publish(channel, b, utime);
  }
};

}  // namespace stewart::daemon
