// The wire: every LCM message stewart-calibd fills, in one place (the detections boundary's
// stereo_detections_t in daemon/detections_wire.hpp). Domain values
// in (a measurement with its legs, the calibration side's pose requests,
// schedule status and parameters), lcm-gen structs out. Live and replay use
// the same functions, so what replay writes into a log is what live publishes.
#pragma once

#include "daemon/calibration_output.hpp"
#include "daemon/config.hpp"
#include "daemon/leg_buffer.hpp"
#include "daemon/measurement_stage.hpp"

#include <stewart/kinematic_params_t.hpp>
#include <stewart/measured_pose_t.hpp>
#include <stewart/pose_request_t.hpp>
#include <stewart/schedule_status_t.hpp>

#include <cstdint>

namespace stewart::daemon {

/// The measured_pose_t of one pair (all fields but stage, latency_us).
void fillMeasuredPose(const Measurement& m, const LegLookup& legs, std::int64_t utime, std::int64_t seq,
                      stewart::measured_pose_t& pose);

std::int8_t wireState(ScheduleState s);
void fillPoseRequest(const PoseRequest& r, stewart::pose_request_t& m);
void fillScheduleStatus(const ScheduleReport& r, stewart::schedule_status_t& m);
void fillParams(const ParameterSet& p, stewart::kinematic_params_t& m);
/// Another daemon's schedule status says it drives the platform (an active schedule in progress, also while it
/// waits at a pose for CONTINUE or at home for the measurement).
bool drivesPlatform(const stewart::schedule_status_t& m);

/// The calibration side's messages as LCM messages on their channels.
class WireOut : public CalibrationOutput {
 public:
  WireOut(Channels channels, MessageOut& out) : channels_(std::move(channels)), out_(out) {}
  void poseRequest(const PoseRequest& r) override;
  void scheduleStatus(const ScheduleReport& r) override;
  void parameters(const ParameterSet& p) override;

 private:
  Channels channels_;
  MessageOut& out_;
};

}  // namespace stewart::daemon
