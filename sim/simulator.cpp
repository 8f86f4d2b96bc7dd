#include "sim/simulator.hpp"

#include "common/config_error.hpp"
#include "common/yaml_util.hpp"
#include "lcmtypes/decode.hpp"

#include <bot_core/image_t.hpp>
#include <bot_core/images_t.hpp>
#include <lcm/lcm-cpp.hpp>
#include <spdlog/spdlog.h>
#include <stewart/leg_readings_t.hpp>
#include <stewart/measured_pose_t.hpp>
#include <stewart/pose_request_t.hpp>

#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <future>
#include <thread>

namespace stewart::sim {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------
// Configuration
// ---------------------------------------------------------------------------
namespace {

std::string resolve(const std::string& base, const std::string& p) {
  const fs::path path(p);
  return path.is_absolute() ? p : (fs::path(base) / path).lexically_normal().string();
}

double numberIn(const yaml::Ctx& c, const std::string& k, double fallback, double lo, double hi, const char* unit) {
  if (!c.has(k)) return fallback;
  const yaml::Ctx v = c.child(k);
  const double x = v.number();
  if (!(x >= lo && x <= hi))
    v.fail("must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "] " + unit + ", got " + std::to_string(x));
  return x;
}

bool boolOr(const yaml::Ctx& c, const std::string& k, bool fallback) {
  if (!c.has(k)) return fallback;
  const yaml::Ctx v = c.child(k);
  try {
    return v.node.as<bool>();
  } catch (const std::exception&) {
    v.fail("must be true or false");
  }
}

Pose poseOf(const yaml::Ctx& c) {
  Pose p;
  if (c.has("t_mm")) p.t = c.child("t_mm").vec3();
  if (c.has("angles_deg")) p.angles = c.child("angles_deg").vec3() * (M_PI / 180.0);
  return p;
}

}  // namespace

SimConfig loadSimConfig(const std::string& path) {
  SimConfig cfg;
  cfg.source = path;
  const yaml::Ctx root = yaml::loadFile(path);
  const std::string base = fs::path(path).parent_path().string();
  cfg.files.platform = resolve(base, root.child("platform").string());
  cfg.files.stereo_calibration = resolve(base, root.child("stereo_calibration").string());
  cfg.files.target_layout = resolve(base, root.child("target_layout").string());
  static_cast<RigWiring&>(cfg) = readRigWiring(root);
  if (!root.has("sim")) return cfg;
  const yaml::Ctx s = root.child("sim");
  if (s.has("truth_channel")) cfg.ch_truth = s.child("truth_channel").string();
  cfg.images_hz = numberIn(s, "images_hz", cfg.images_hz, 0.1, 200, "Hz");
  cfg.legs_hz = numberIn(s, "legs_hz", cfg.legs_hz, 1, 5000, "Hz");
  if (s.has("epoch_us")) cfg.epoch_us = static_cast<std::int64_t>(numberIn(s, "epoch_us", 0, 0, 4e15, "us"));
  if (s.has("camera_position_mm")) cfg.scene.camera_position = s.child("camera_position_mm").vec3();
  if (s.has("camera_look_at_mm")) cfg.scene.camera_look_at = s.child("camera_look_at_mm").vec3();
  if (s.has("tool_pose")) {
    cfg.scene.tool_pose_set = true;
    cfg.scene.tool_pose = poseOf(s.child("tool_pose"));
  }
  cfg.scene.plate_radius_mm = numberIn(s, "plate_radius_mm", cfg.scene.plate_radius_mm, 50, 2000, "mm");
  cfg.scene.plate_thickness_mm = numberIn(s, "plate_thickness_mm", cfg.scene.plate_thickness_mm, 1, 500, "mm");
  if (s.has("render")) {
    const yaml::Ctx r = s.child("render");
    cfg.render.blur_sigma_px = numberIn(r, "blur_sigma_px", cfg.render.blur_sigma_px, 0, 10, "px");
    cfg.render.noise_sigma = numberIn(r, "noise_sigma", cfg.render.noise_sigma, 0, 50, "grey levels");
    cfg.render.ink = numberIn(r, "ink", cfg.render.ink, 0, 255, "grey levels");
    cfg.render.supersample = static_cast<int>(numberIn(r, "supersample", cfg.render.supersample, 1, 16, ""));
    cfg.render.dot_supersample = static_cast<int>(numberIn(r, "dot_supersample", cfg.render.dot_supersample, 1, 64, ""));
    cfg.render.optical_oversample =
        static_cast<int>(numberIn(r, "optical_oversample", cfg.render.optical_oversample, 0, 4, ""));
    cfg.render.occlusion = boolOr(r, "occlusion", cfg.render.occlusion);
    cfg.render.clutter = boolOr(r, "clutter", cfg.render.clutter);
    cfg.render.threads = static_cast<int>(numberIn(r, "threads", cfg.render.threads, 1, 2, ""));
  }
  if (s.has("actuators")) {
    const yaml::Ctx a = s.child("actuators");
    cfg.controller.limits.v_max = numberIn(a, "v_max_mm_s", cfg.controller.limits.v_max, 0.1, 1e4, "mm/s");
    cfg.controller.limits.a_max = numberIn(a, "a_max_mm_s2", cfg.controller.limits.a_max, 0.1, 1e6, "mm/s^2");
  }
  if (s.has("encoder")) {
    const yaml::Ctx e = s.child("encoder");
    cfg.controller.encoder_resolution_mm = numberIn(e, "resolution_mm", cfg.controller.encoder_resolution_mm, 0, 1, "mm");
    cfg.controller.encoder_noise_mm = numberIn(e, "noise_mm", cfg.controller.encoder_noise_mm, 0, 1, "mm");
  }
  if (s.has("effects")) {
    const yaml::Ctx e = s.child("effects");
    cfg.effects.base_target_sigma_mm = numberIn(e, "base_target_sigma_mm", 0, 0, 10, "mm");
    cfg.effects.platform_target_sigma_mm = numberIn(e, "platform_target_sigma_mm", 0, 0, 10, "mm");
    if (e.has("bb_offset")) cfg.effects.bb_offset = poseOf(e.child("bb_offset"));
    if (e.has("aa_offset")) cfg.effects.aa_offset = poseOf(e.child("aa_offset"));
  }
  cfg.truth_mean_position_mm = numberIn(s, "truth_mean_position_mm", cfg.truth_mean_position_mm, 0, 50, "mm");
  if (s.has("truth_mean_orientation_deg")) {
    const yaml::Ctx c = s.child("truth_mean_orientation_deg");
    const auto v = c.numbers(2);
    if (!(v[0] >= 0 && v[1] >= v[0])) c.fail("must be [low, high] with 0 <= low <= high (deg)");
    cfg.truth_mean_orientation_deg = {v[0], v[1]};
  }
  yaml::warnKeys(s);  // the sim: section (the daemon warns about the rest of the file)
  return cfg;
}

// ---------------------------------------------------------------------------
// Transports
// ---------------------------------------------------------------------------
namespace {

class LogTransport final : public Transport {
 public:
  explicit LogTransport(const std::string& path) : log_(path, "w") {}
  bool good() const { return log_.good(); }
  bool realTime() const override { return false; }
  bool publish(const std::string& channel, const std::uint8_t* data, int n, std::int64_t utime) override {
    lcm::LogEvent ev{};
    ev.timestamp = utime;
    ev.channel = channel;
    ev.datalen = n;
    ev.data = const_cast<std::uint8_t*>(data);
    return log_.writeEvent(&ev) == 0;
  }

 private:
  lcm::LogFile log_;
};

class LcmTransport final : public Transport {
 public:
  LcmTransport(const std::string& url, const std::optional<std::string>& legs_url, std::string legs_channel,
               const std::string& request_channel, std::function<void(const void*, int)> on_request)
      : lcm_(url), legs_channel_(std::move(legs_channel)), on_request_(std::move(on_request)) {
    if (legs_url) legs_ = std::make_unique<lcm::LCM>(*legs_url);
    if (lcm_.good()) lcm_.subscribeFunction(request_channel, &LcmTransport::onMessage, this);
  }
  bool good() const { return lcm_.good() && (!legs_ || legs_->good()); }
  bool realTime() const override { return true; }
  bool publish(const std::string& channel, const std::uint8_t* data, int n, std::int64_t) override {
    lcm::LCM& l = legs_ && channel == legs_channel_ ? *legs_ : lcm_;
    return l.publish(channel, data, static_cast<unsigned>(n)) == 0;
  }
  void poll(int timeout_ms) override { lcm_.handleTimeout(std::max(0, timeout_ms)); }

 private:
  static void onMessage(const lcm::ReceiveBuffer* rbuf, const std::string&, LcmTransport* self) {
    if (self->on_request_) self->on_request_(rbuf->data, static_cast<int>(rbuf->data_size));
  }
  lcm::LCM lcm_;
  std::unique_ptr<lcm::LCM> legs_;
  std::string legs_channel_;
  std::function<void(const void*, int)> on_request_;
};

std::int64_t wallMicros() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace

std::unique_ptr<Transport> makeLogTransport(const std::string& path, std::string* error) {
  auto t = std::make_unique<LogTransport>(path);
  if (!t->good()) {
    if (error) *error = "cannot open the LCM log '" + path + "' for writing — check the directory and permissions";
    return nullptr;
  }
  return t;
}

std::unique_ptr<Transport> makeLcmTransport(const std::string& url, const std::optional<std::string>& legs_url,
                                            const std::string& legs_channel, const std::string& request_channel,
                                            std::function<void(const void*, int)> on_request, std::string* error) {
  auto t = std::make_unique<LcmTransport>(url, legs_url, legs_channel, request_channel, std::move(on_request));
  if (!t->good()) {
    if (error) *error = "cannot open LCM with URL '" + url + (legs_url ? "' / '" + *legs_url : std::string()) +
                        "' — check the URL; run udpm inside scripts/netns-run";
    return nullptr;
  }
  return t;
}

// ---------------------------------------------------------------------------
// Simulator
// ---------------------------------------------------------------------------
namespace {
Scene sceneWithEffects(const SimConfig& cfg, const Geometry& truth, std::uint64_t seed) {
  Scene s = makeScene(cfg.files, cfg.scene, &truth);
  SceneEffects e = cfg.effects;
  e.seed = seed;
  s.applyEffects(e);
  return s;
}
ControllerOptions seeded(ControllerOptions o, std::uint64_t seed) {
  o.seed = seed * 0x9e3779b97f4a7c15ULL + 7;
  return o;
}
RenderOptions seeded(RenderOptions o, std::uint64_t seed) {
  o.seed = seed;
  return o;
}
}  // namespace

Simulator::Simulator(const SimConfig& cfg, const Geometry& nominal, const Truth& truth, std::uint64_t seed)
    : cfg_(cfg),
      nominal_(nominal),
      truth_(truth),
      scene_(sceneWithEffects(cfg, truth_.geometry, seed)),
      controller_(nominal_, truth_, seeded(cfg.controller, seed)),
      renderer_(scene_, seeded(cfg.render, seed)) {}

bool Simulator::requestPose(const Pose& X, std::string* reason, double max_speed_mm_s,
                            double max_angular_speed_rad_s) {
  ++requests_;
  std::string why;
  const bool ok = controller_.requestPose(X, &why, max_speed_mm_s, max_angular_speed_rad_s);
  if (!ok) {
    ++refused_;
    controller_message_ = why;
  } else {
    controller_message_.clear();
  }
  if (reason) *reason = why;
  return ok;
}

void Simulator::onPoseRequestMessage(const void* data, int n) {
  stewart::pose_request_t m;
  if (n < 0 || lcmio::decodeMessage(m, data, static_cast<std::size_t>(n)) != lcmio::DecodeStatus::Ok) {
    spdlog::warn("pose request: malformed message ({} bytes) ignored", n);
    return;
  }
  Pose X;
  for (int i = 0; i < 3; ++i) {
    X.t[i] = m.t_mm[i];
    X.angles[i] = m.angles_rad[i];
  }
  std::string why;
  if (!X.allFinite()) {
    ++requests_;
    ++refused_;
    controller_message_ = "pose request refused: not finite";
    spdlog::warn("{}", controller_message_);
    return;
  }
  if (requestPose(X, &why, m.max_speed_mm_s, m.max_angular_speed_rad_s))
    spdlog::info("pose request {}/{}: moving to t = [{:.2f}, {:.2f}, {:.2f}] mm", m.index + 1, m.total, X.t.x(), X.t.y(),
                 X.t.z());
  else
    spdlog::warn("pose request {}/{}: {}", m.index + 1, m.total, why);
}

void Simulator::publishLegs(Transport& out, std::int64_t utime) {
  stewart::leg_readings_t m{};
  m.utime = utime;
  m.seq = ++leg_seq_;
  const LegVector q = controller_.readings();
  for (int i = 0; i < kLegs; ++i) m.q_mm[i] = q[i];
  m.controller_state = controller_.moving() ? stewart::leg_readings_t::STATE_MOVING : stewart::leg_readings_t::STATE_HOLDING;
  m.controller_message = controller_message_;
  const int n = m.getEncodedSize();
  if (buf_.size() < static_cast<std::size_t>(n)) buf_.resize(static_cast<std::size_t>(n));
  m.encode(buf_.data(), 0, n);
  out.publish(cfg_.channels.legs, buf_.data(), n, utime);
}

void Simulator::expose(Exposure& e, std::int64_t utime, bool platform_present) {
  e.truth = controller_.truePose();
  e.motors = controller_.motorPositions();
  e.utime = utime;
  e.frame = static_cast<std::uint64_t>(pair_seq_++);
  e.present = platform_present;
  e.render_ms = 0;
}

void Simulator::renderExposure(Exposure& e) {
  const auto t0 = std::chrono::steady_clock::now();
  renderer_.render(e.truth.pose, e.frame, e.left, e.right, nullptr, nullptr, e.present);
  e.render_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

void Simulator::sendPair(Transport& out, const Exposure& e, RunStats& st) {
  const std::int64_t utime = e.utime;
  const FkResult& truth = e.truth;
  st.render_ms_mean += e.render_ms;
  st.render_ms_max = std::max(st.render_ms_max, e.render_ms);

  auto fill = [&](bot_core::image_t& img, const cv::Mat& g) {
    img.utime = utime;
    img.width = g.cols;
    img.height = g.rows;
    img.row_stride = g.cols;
    img.pixelformat = bot_core::image_t::PIXEL_FORMAT_GRAY;
    img.data.assign(g.datastart, g.dataend);
    img.size = static_cast<std::int32_t>(img.data.size());
    img.nmetadata = 0;
    img.metadata.clear();
  };
  auto send = [&](const auto& msg, const std::string& ch) {
    const int n = msg.getEncodedSize();
    if (buf_.size() < static_cast<std::size_t>(n)) buf_.resize(static_cast<std::size_t>(n));
    msg.encode(buf_.data(), 0, n);
    out.publish(ch, buf_.data(), n, utime);
  };
  if (cfg_.image_layout == InputMode::ImagePair) {
    bot_core::image_t img;
    fill(img, e.left);
    send(img, cfg_.channels.left);
    fill(img, e.right);
    send(img, cfg_.channels.right);
  } else {
    static thread_local bot_core::images_t pair;
    pair.utime = utime;
    pair.n_images = 2;
    pair.image_types = {bot_core::images_t::LEFT, bot_core::images_t::RIGHT};
    pair.images.resize(2);
    fill(pair.images[0], e.left);
    fill(pair.images[1], e.right);
    send(pair, cfg_.channels.stereo);
  }
  // Ground truth at the exposure (measured_pose_t with STATUS_TRUTH).
  stewart::measured_pose_t t{};
  t.utime = utime;
  t.seq = static_cast<std::int64_t>(e.frame) + 1;
  t.status = truth.ok() ? stewart::measured_pose_t::STATUS_TRUTH : stewart::measured_pose_t::STATUS_POSE_FAILED;
  t.reason = truth.ok() ? "ground truth of stewart-sim" : "true forward kinematics did not converge";
  const Eigen::Quaterniond q(rotationFromEuler(truth.pose.angles));
  for (int i = 0; i < 3; ++i) {
    t.t_mm[i] = truth.pose.t(i);
    t.angles_rad[i] = truth.pose.angles(i);
  }
  t.quaternion[0] = q.w();
  t.quaternion[1] = q.x();
  t.quaternion[2] = q.y();
  t.quaternion[3] = q.z();
  for (int i = 0; i < kLegs; ++i) t.q_mm[i] = e.motors[i];
  t.legs_status = stewart::measured_pose_t::LEGS_INTERPOLATED;
  t.n_targets = 0;
  t.stage = "truth";
  send(t, cfg_.ch_truth);
  ++st.pairs;
}

RunStats Simulator::run(Transport& out, const RunOptions& o, const std::atomic<bool>& stop) {
  RunStats st;
  const std::int64_t leg_dt = std::max<std::int64_t>(1, std::llround(1e6 / cfg_.legs_hz));
  const std::int64_t img_dt = std::max<std::int64_t>(1, std::llround(1e6 / cfg_.images_hz));
  const std::int64_t end = o.duration_s > 0 ? std::llround(o.duration_s * 1e6) : INT64_MAX;
  const bool live = out.realTime();
  const std::int64_t survey_end = std::llround(o.survey_s * 1e6);
  const std::int64_t epoch = live ? wallMicros() : cfg_.epoch_us;
  const auto wall0 = std::chrono::steady_clock::now();

  std::vector<Pose> poses;
  if (o.schedule) {
    poses = o.schedule->calibration;
    poses.insert(poses.end(), o.schedule->validation.begin(), o.schedule->validation.end());
  }
  std::size_t next_pose = 0;
  bool dwelling = false, settled_wait = false;
  std::int64_t dwell_until = 0;
  auto requestNext = [&](std::int64_t) {
    while (next_pose < poses.size()) {
      std::string why;
      const Pose& X = poses[next_pose++];
      if (requestPose(X, &why)) {
        settled_wait = true;
        dwelling = false;
        if (!o.quiet) spdlog::info("schedule pose {}/{}", next_pose, poses.size());
        return true;
      }
      spdlog::warn("schedule pose {}/{}: {}", next_pose, poses.size(), why);
    }
    return false;
  };
  if (!poses.empty() && !requestNext(0)) {
    st.stopped_by = "schedule";
    return st;
  }

  std::int64_t t = 0, next_leg = 0, next_img = 0, t_ctrl = 0;
  std::array<Exposure, kRenderQueue> slots;  // live: a ring of exposures in order, [head, head + queued)
  int head = 0, queued = 0;
  std::future<void> pending;  // live mode: the render of slots[head] on a worker thread
  auto startRender = [&] {
    if (!pending.valid() && queued > 0) {
      Exposure* job = &slots[static_cast<std::size_t>(head)];
      pending = std::async(std::launch::async, [this, job] { renderExposure(*job); });
    }
  };
  auto finishRender = [&] {  // the front pair is rendered: out it goes, the next one starts
    pending.get();
    sendPair(out, slots[static_cast<std::size_t>(head)], st);
    head = (head + 1) % kRenderQueue;
    --queued;
    startRender();
  };
  st.stopped_by = "signal";
  while (!stop.load()) {
    const std::int64_t next = std::min(next_leg, next_img);
    if (next >= end) {
      st.stopped_by = "duration";
      break;
    }
    if (live) {
      // Real time: wait for the event's wall time, dispatching pose requests meanwhile.
      for (;;) {
        const auto due = wall0 + std::chrono::microseconds(next);
        const auto now = std::chrono::steady_clock::now();
        if (now >= due || stop.load()) break;
        const auto left_us = std::chrono::duration_cast<std::chrono::microseconds>(due - now).count();
        if (left_us > 1500) out.poll(static_cast<int>(std::min<std::int64_t>(left_us / 1000 - 1, 50)));
        else std::this_thread::sleep_until(due);
      }
      if (stop.load()) break;
      out.poll(0);
    }
    t = next;
    if (t > t_ctrl) {
      controller_.step(static_cast<double>(t - t_ctrl) * 1e-6);
      t_ctrl = t;
    }
    // Schedule: wait for the actuators to stop, dwell, go on.
    if (!poses.empty() || settled_wait || dwelling) {
      if (settled_wait && !controller_.moving()) {
        settled_wait = false;
        dwelling = true;
        dwell_until = t + std::llround(o.dwell_s * 1e6);
        ++st.poses_visited;
      }
      if (dwelling && t >= dwell_until) {
        dwelling = false;
        if (!requestNext(t)) {
          st.stopped_by = "schedule";
          break;
        }
      }
    }
    const std::int64_t utime = epoch + t;
    if (next_leg <= next_img) {
      publishLegs(out, utime);
      ++st.legs;
      next_leg += leg_dt;
    } else {
      if (!live) {
        Exposure& e = slots[0];
        expose(e, utime, t >= survey_end);
        renderExposure(e);
        sendPair(out, e, st);
      } else if (queued == kRenderQueue) {
        ++st.dropped;  // every slot still waits for its render: this exposure is lost, as a busy camera loses it
      } else {
        expose(slots[static_cast<std::size_t>((head + queued) % kRenderQueue)], utime, t >= survey_end);
        ++queued;
        startRender();
      }
      next_img += img_dt;
    }
    // Live: a finished pair goes out as soon as it is there (the legs keep their rate meanwhile).
    if (pending.valid() && pending.wait_for(std::chrono::seconds(0)) == std::future_status::ready) finishRender();
  }
  while (pending.valid()) finishRender();
  st.requests = requests_;
  st.refused = refused_;
  st.sim_seconds = static_cast<double>(t) * 1e-6;
  st.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  if (st.pairs > 0) st.render_ms_mean /= static_cast<double>(st.pairs);
  return st;
}

}  // namespace stewart::sim
