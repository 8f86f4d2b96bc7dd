// Shared by the schedule tests: a sink that records what a capture mode reports, the reference
// platform, and simulated time with the simulated controller of sim/ (legs 500 Hz, poses 20 Hz).
#pragma once

#include "daemon/schedule/schedule_runner.hpp"
#include "kinematics/geometry_yaml.hpp"
#include "sim/controller.hpp"

#include <random>
#include <string>
#include <vector>

namespace stewart::daemon::test {


inline Geometry reference() { return loadGeometry(std::string(STEWART_SOURCE_DIR) + "/config/platforms/reference.yaml"); }

struct Recorder : ScheduleSink {
  std::vector<PoseTarget> requests;
  std::vector<ScheduleState> states;
  std::vector<std::string> messages;
  std::vector<CapturedSample> captured;
  std::vector<std::string> skips;
  std::vector<CapturedSample> identify_with;
  int identify_calls = 0;
  int ignore_requests = 0;  ///< the controller does not move for the first requests
  sim::SimulatedController* ctrl = nullptr;
  void requestPose(const PoseTarget& t) override {
    requests.push_back(t);
    if (ctrl && static_cast<int>(requests.size()) > ignore_requests) ctrl->requestPose(t.pose);
  }
  void stateChanged(ScheduleState s, const PoseTarget*, const std::string& m) override {
    states.push_back(s);
    messages.push_back(m);
  }
  void sampleCaptured(const CapturedSample& s) override { captured.push_back(s); }
  void poseSkipped(const PoseTarget&, const std::string& r) override { skips.push_back(r); }
  void startIdentification(const std::vector<CapturedSample>& s) override {
    identify_with = s;
    ++identify_calls;
  }
};

/// Runs simulated time: legs at 500 Hz, poses at 20 Hz (invalid when `blind`).
inline void run(ScheduleRunner& r, sim::SimulatedController& c, std::int64_t& t, std::int64_t until, std::mt19937_64& rng,
         bool blind = false) {
  std::normal_distribution<double> n(0, 1);
  for (; t < until; t += 2000) {
    c.step(0.002);
    r.onLegs(t, c.readings());
    if (t % 50000 == 0) {
      const FkResult real = c.truePose();
      Pose m = real.pose;
      for (int k = 0; k < 3; ++k) m.t[k] += 0.01 * n(rng);
      for (int k = 0; k < 3; ++k) m.angles[k] += 5e-5 * n(rng);
      Vec6 v;
      v << Vec3::Constant(1e-4), Vec3::Constant(2.5e-9);
      r.onPose(t, m, v.asDiagonal(), real.ok() && !blind, "fewer than 3 targets in cluster aa");
    }
    if (t % 100000 == 0) r.tick(t);
    if (r.state() == ScheduleState::Identifying || r.state() == ScheduleState::Fault) return;
  }
}

/// The reference platform with an ideal truth (the nominal geometry) and its simulated controller, which obeys
/// what `rec` is asked to request.
struct IdealRig {
  Geometry g = reference();
  sim::Truth truth = [this] {
    sim::Truth t;
    t.geometry = g;
    return t;
  }();
  sim::SimulatedController ctrl{g, truth};
  Recorder rec;
  IdealRig() { rec.ctrl = &ctrl; }
  IdealRig(const IdealRig&) = delete;  // ctrl refers to g and truth
};

}  // namespace stewart::daemon::test
