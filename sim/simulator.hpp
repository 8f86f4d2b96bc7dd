// stewart-sim's run loop ([E1]): the simulated controller, the two cameras and
// the clock, publishing through a Transport (LCM in real time, or an LCM log
// file on a simulated clock). See sim/README.md for every option.
#pragma once

#include "common/rig_wiring.hpp"
#include "kinematics/schedule_io.hpp"
#include "sim/controller.hpp"
#include "sim/render.hpp"
#include "sim/scene.hpp"
#include "sim/truth.hpp"

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace stewart::sim {

/// What stewart-sim takes from the daemon's configuration (config/rig.yaml) and its `sim:` section.
/// The shared parts (lcm_url, lcm_url_legs, channels, input.mode: two image_t channels or one images_t) come from
/// common/rig_wiring, the daemon's reader.
struct SimConfig : RigWiring {
  std::string source;  ///< the file
  SceneFiles files;
  std::string ch_truth = "STEWART_SIM_TRUTH";  ///< sim.truth_channel
  // sim: section
  double images_hz = 20, legs_hz = 500;
  std::int64_t epoch_us = 1700000000000000;  ///< --log mode: utime of simulated time 0
  SceneOptions scene;
  RenderOptions render;
  ControllerOptions controller;
  SceneEffects effects;
  double truth_mean_position_mm = 2.5;
  std::array<double, 2> truth_mean_orientation_deg{0.2, 0.35};  ///< accepted range of the draw (deg)
};

/// Throws ConfigError "FILE:LINE: KEY: what — what to do".
SimConfig loadSimConfig(const std::string& path);

/// Where the messages go and where requests come from.
class Transport {
 public:
  virtual ~Transport() = default;
  virtual bool realTime() const = 0;
  /// Publishes an encoded message; `utime` is the message's time (the log's event time).
  virtual bool publish(const std::string& channel, const std::uint8_t* data, int n, std::int64_t utime) = 0;
  /// Waits at most timeout_ms for incoming messages and dispatches them (real-time transports).
  virtual void poll(int timeout_ms) { (void)timeout_ms; }
};

struct RunOptions {
  double duration_s = 0;        ///< simulated seconds; 0 = until the schedule ends or a signal
  const Schedule* schedule = nullptr;  ///< visit its calibration then validation poses
  double dwell_s = 2.0;         ///< at each schedule pose once the actuators have stopped
  /// The first survey_s seconds the platform is not in the images (removed, so that the
  /// daemon can measure bb_T_ee, Eq. 15, from frames that see {bb} and {ee}).
  double survey_s = 0;
  bool quiet = false;
};

struct RunStats {
  std::int64_t pairs = 0, legs = 0, requests = 0, refused = 0, poses_visited = 0;
  std::int64_t dropped = 0;  ///< live: exposures lost because the previous pair was still rendering
  double render_ms_mean = 0, render_ms_max = 0;
  double sim_seconds = 0, wall_seconds = 0;
  std::string stopped_by;  ///< "duration", "schedule", "signal", "transport"
};

class Simulator {
 public:
  Simulator(const SimConfig& cfg, const Geometry& nominal, const Truth& truth, std::uint64_t seed);

  /// A pose request (from stewart.pose_request_t); false (with the reason) when refused.
  bool requestPose(const Pose& X, std::string* reason = nullptr, double max_speed_mm_s = 0,
                   double max_angular_speed_rad_s = 0);
  /// Decodes and applies an encoded stewart.pose_request_t.
  void onPoseRequestMessage(const void* data, int n);

  RunStats run(Transport& out, const RunOptions& o, const std::atomic<bool>& stop);

  SimulatedController& controller() { return controller_; }
  StereoRenderer& renderer() { return renderer_; }
  const Scene& scene() const { return scene_; }

 private:
  void publishLegs(Transport& out, std::int64_t utime);
  struct Exposure {
    FkResult truth;
    LegVector motors = LegVector::Zero();
    std::int64_t utime = 0;
    std::uint64_t frame = 0;
    bool present = true;
    double render_ms = 0;
    cv::Mat left, right;  ///< the rendered pair (the slot's images, reused)
  };
  /// Live mode: exposures waiting to be rendered or sent, in order — a camera's frame buffer. The
  /// renders run one at a time on a worker (one renderer); an exposure is lost only when all
  /// kRenderQueue slots are taken, so a render that overruns its slot while the daemon's detection
  /// shares the cores delays the pairs behind it instead of dropping the next one.
  static constexpr int kRenderQueue = 4;
  void expose(Exposure& e, std::int64_t utime, bool platform_present);  ///< state of the rig at an exposure
  void renderExposure(Exposure& e);                                     ///< into e.left, e.right
  void sendPair(Transport& out, const Exposure& e, RunStats& st);

  SimConfig cfg_;
  Geometry nominal_;
  Truth truth_;
  Scene scene_;
  SimulatedController controller_;
  StereoRenderer renderer_;
  std::int64_t leg_seq_ = 0, pair_seq_ = 0;
  std::string controller_message_;
  std::vector<std::uint8_t> buf_;
  std::int64_t requests_ = 0, refused_ = 0;
};

/// Writes straight into an LCM log file (no network).
std::unique_ptr<Transport> makeLogTransport(const std::string& path, std::string* error);

}  // namespace stewart::sim

namespace stewart::sim {
/// LCM in real time: publishes on `url` (leg readings on `legs_url` when set) and
/// hands every message of `request_channel` to `on_request`.
std::unique_ptr<Transport> makeLcmTransport(const std::string& url, const std::optional<std::string>& legs_url,
                                            const std::string& legs_channel, const std::string& request_channel,
                                            std::function<void(const void*, int)> on_request, std::string* error);
}  // namespace stewart::sim
