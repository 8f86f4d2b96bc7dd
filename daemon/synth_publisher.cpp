#include "daemon/synth_publisher.hpp"

#include "daemon/daemon.hpp"
#include "kinematics/inverse_kinematics.hpp"

#include <bot_core/image_t.hpp>
#include <bot_core/images_t.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <spdlog/spdlog.h>
#include <stewart/leg_readings_t.hpp>
#include <stewart/measured_pose_t.hpp>

#include <chrono>
#include <cmath>
#include <limits>
#include <random>
#include <thread>

namespace stewart::daemon {

using bot_core::image_t;
using bot_core::images_t;

Pose synthPose(const Pose& home, const SynthOptions& o, double t) {
  // Six incommensurate sinusoids with seeded phases (smooth, bounded, repeatable).
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> phase(0, 2 * M_PI);
  static const double kRatio[6] = {1.0, 1.31, 1.73, 1.13, 1.57, 1.91};
  Pose p = home;
  for (int i = 0; i < 6; ++i) {
    const double w = 2 * M_PI * kRatio[i] / o.period_s;
    const double s = std::sin(w * t + phase(rng));
    if (i < 3) p.t(i) += o.amplitude_mm * s;
    else p.angles(i - 3) += deg2rad(o.amplitude_deg) * s;
  }
  return p;
}

namespace {

void sleepUntil(std::chrono::steady_clock::time_point t) { std::this_thread::sleep_until(t); }

struct Publisher {
  const DaemonConfig& cfg;
  const SynthOptions& o;
  lcm::LCM& lcm;
  lcm::LCM& legs_lcm;
  DotRig rig;
  cv::Mat background;
  std::array<cv::Mat, 2> grey;
  images_t pair;
  std::vector<std::uint8_t> buf;
  std::vector<Pose> prerendered_pose;
  std::int64_t leg_seq = 0;
  SynthStats stats;

  Publisher(const DaemonConfig& c, const SynthOptions& opt, lcm::LCM& l, lcm::LCM& legs)
      : cfg(c), o(opt), lcm(l), legs_lcm(legs), rig(makeDotRig(c.measurement.dots)), background(makeBackground(c.width, c.height, opt.seed)) {
    for (auto& g : grey) g.create(c.height, c.width, CV_8UC1);
    pair.n_images = 2;
    pair.image_types = {images_t::LEFT, images_t::RIGHT};
    pair.images.resize(2);
  }

  void fillImage(image_t& img, const cv::Mat& g, std::int64_t utime) {
    img.utime = utime;
    img.width = g.cols;
    img.height = g.rows;
    img.nmetadata = 0;
    img.metadata.clear();
    if (o.format == "GRAY") {
      img.pixelformat = image_t::PIXEL_FORMAT_GRAY;
      img.row_stride = g.cols;
      img.data.assign(g.datastart, g.dataend);
    } else if (o.format == "BGR" || o.format == "RGB") {
      cv::Mat c;
      cv::cvtColor(g, c, o.format == "BGR" ? cv::COLOR_GRAY2BGR : cv::COLOR_GRAY2RGB);
      img.pixelformat = o.format == "BGR" ? static_cast<int>(image_t::PIXEL_FORMAT_BGR) : static_cast<int>(image_t::PIXEL_FORMAT_RGB);
      img.row_stride = 3 * g.cols;
      img.data.assign(c.datastart, c.dataend);
    } else {  // MJPEG-labelled compressed payloads: JPEG or PNG
      img.pixelformat = image_t::PIXEL_FORMAT_MJPEG;
      img.row_stride = 0;
      std::vector<int> params;
      if (o.format == "MJPEG") params = {cv::IMWRITE_JPEG_QUALITY, 95};
      else params = {cv::IMWRITE_PNG_COMPRESSION, 1};
      cv::imencode(o.format == "MJPEG" ? ".jpg" : ".png", g, img.data, params);
    }
    img.size = static_cast<std::int32_t>(img.data.size());
  }

  void render(const Pose& p, std::int64_t utime) {
    for (int c = 0; c < 2; ++c) {
      renderDots(rig, c, p, background, grey[static_cast<std::size_t>(c)]);
      fillImage(pair.images[static_cast<std::size_t>(c)], grey[static_cast<std::size_t>(c)], utime);
    }
    pair.utime = utime;
  }

  void publishRaw(const std::string& ch, const std::vector<std::uint8_t>& b, std::size_t n) {
    lcm.publish(ch, b.data(), static_cast<unsigned>(n));
  }

  template <class Msg>
  std::size_t encode(const Msg& m) {
    const int n = m.getEncodedSize();
    if (buf.size() < static_cast<std::size_t>(n)) buf.resize(static_cast<std::size_t>(n));
    m.encode(buf.data(), 0, n);
    return static_cast<std::size_t>(n);
  }

  void publishPair(std::int64_t utime) {
    if (cfg.input_mode == InputMode::ImagesT) {
      publishRaw(cfg.channels.stereo, buf, encode(pair));
    } else {
      for (int c = 0; c < 2; ++c) {
        pair.images[static_cast<std::size_t>(c)].utime = utime;
        publishRaw(c == 0 ? cfg.channels.left : cfg.channels.right, buf, encode(pair.images[static_cast<std::size_t>(c)]));
      }
    }
  }

  void publishTruth(const Pose& p, std::int64_t utime, std::int64_t seq) {
    stewart::measured_pose_t t{};
    t.utime = utime;
    t.seq = seq;
    t.status = stewart::measured_pose_t::STATUS_TRUTH;
    t.reason = "ground truth of stewart-synth-rig";
    const Eigen::Quaterniond q(rotationFromEuler(p.angles));
    for (int i = 0; i < 3; ++i) {
      t.t_mm[i] = p.t(i);
      t.angles_rad[i] = p.angles(i);
    }
    t.quaternion[0] = q.w(); t.quaternion[1] = q.x(); t.quaternion[2] = q.y(); t.quaternion[3] = q.z();
    const IkResult ik = inverseKinematics(cfg.platform, p);
    t.legs_status = ik.ok ? stewart::measured_pose_t::LEGS_INTERPOLATED : stewart::measured_pose_t::LEGS_UNAVAILABLE;
    for (int i = 0; i < 6; ++i) t.q_mm[i] = ik.q(i);
    t.n_targets = 0;
    t.stage = "truth";
    lcm.publish(o.truth_channel, &t);
  }

  void publishLegs(const Pose& p, std::int64_t utime, std::int64_t seq, double nan_leg = 0) {
    stewart::leg_readings_t m{};
    m.utime = utime;
    m.seq = seq;
    const IkResult ik = inverseKinematics(cfg.platform, p);
    for (int i = 0; i < 6; ++i) m.q_mm[i] = ik.q(i);
    if (nan_leg != 0) m.q_mm[2] = nan_leg;
    m.controller_state = stewart::leg_readings_t::STATE_MOVING;
    legs_lcm.publish(cfg.channels.legs, &m);
    ++stats.legs;
  }

  /// Every bad input of issue [D1], once each (see daemon/README.md, "Bad input").
  void injectBadInputs(const Pose& p, std::int64_t utime, const std::atomic<bool>& stop) {
    auto bad = [&](const char* what) {
      ++stats.bad;
      if (!o.quiet) spdlog::info("bad input: {}", what);
      std::this_thread::sleep_for(std::chrono::milliseconds(60));  // let a 6.3 MB message drain
    };
    render(p, utime);
    // Each large bad message goes out three times, 60 ms apart: over udpm a single 6 MB message
    // can be lost in the kernel under load, and every kind must reach the daemon at least once.
    const auto sendBad = [&](const std::string& channel, std::size_t n) {
      for (int k = 0; k < 3; ++k) {
        publishRaw(channel, buf, n);
        std::this_thread::sleep_for(std::chrono::milliseconds(60));
      }
    };
    const std::string& ch = cfg.input_mode == InputMode::ImagesT ? cfg.channels.stereo : cfg.channels.left;
    const auto encodeImage = [&]() {
      return cfg.input_mode == InputMode::ImagesT ? encode(pair) : encode(pair.images[0]);
    };
    // 1. wrong fingerprint: a leg message on the image channel, and an image on the legs channel
    { stewart::leg_readings_t m{}; lcm.publish(ch, &m); bad("wrong fingerprint on the image channel"); }
    { std::size_t n = encodeImage(); legs_lcm.publish(cfg.channels.legs, buf.data(), static_cast<unsigned>(std::min<std::size_t>(n, 4096))); bad("image bytes on the legs channel"); }
    // 2. truncated
    { std::size_t n = encodeImage(); sendBad(ch, n / 2); bad("truncated image message"); }
    { stewart::leg_readings_t m{}; m.seq = 0; std::size_t n = encode(m); legs_lcm.publish(cfg.channels.legs, buf.data(), static_cast<unsigned>(n - 9)); bad("truncated leg message"); }
    // 3. size ≠ width × height (data cut, size field consistent with the cut)
    {
      image_t& im = pair.images[0];
      const auto keep = im.data;
      im.data.resize(im.data.size() - static_cast<std::size_t>(im.width));
      im.size = static_cast<std::int32_t>(im.data.size());
      sendBad(ch, encodeImage());
      im.data = keep;
      im.size = static_cast<std::int32_t>(im.data.size());
      bad("image size disagrees with row_stride × height");
    }
    // 4. size disagrees with the calibration (half-size images)
    {
      cv::Mat small;
      cv::resize(grey[0], small, cv::Size(cfg.width / 2, cfg.height / 2));
      for (auto& im : pair.images) fillImage(im, small, utime);
      sendBad(ch, encodeImage());
      render(p, utime);
      bad("images smaller than the calibrated size");
    }
    // 5. unknown pixel format
    {
      const int f = pair.images[0].pixelformat;
      pair.images[0].pixelformat = image_t::PIXEL_FORMAT_YUYV;
      sendBad(ch, encodeImage());
      std::this_thread::sleep_for(std::chrono::milliseconds(60));
      pair.images[0].pixelformat = 123456;
      sendBad(ch, encodeImage());
      pair.images[0].pixelformat = f;
      bad("unknown pixel formats (YUYV, 123456)");
    }
    // 6. corrupt JPEG and PNG
    {
      image_t& im = pair.images[0];
      const auto keep = im;
      std::vector<std::uint8_t> jpg;
      cv::imencode(".jpg", grey[0], jpg);
      jpg.resize(jpg.size() / 3);  // truncated stream
      std::mt19937 rng(static_cast<std::uint32_t>(o.seed));
      for (std::size_t i = 600; i < jpg.size(); i += 97) jpg[i] = static_cast<std::uint8_t>(rng());
      im.pixelformat = image_t::PIXEL_FORMAT_MJPEG;
      im.row_stride = 0;
      im.data = jpg;
      im.size = static_cast<std::int32_t>(im.data.size());
      sendBad(ch, encodeImage());
      std::vector<std::uint8_t> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
      for (int i = 0; i < 5000; ++i) png.push_back(static_cast<std::uint8_t>(rng()));
      im.data = png;
      im.size = static_cast<std::int32_t>(im.data.size());
      sendBad(ch, encodeImage());
      im = keep;
      bad("corrupt JPEG and PNG payloads");
    }
    // 7. an images_t without RIGHT (one camera stopped inside a combined driver)
    if (cfg.input_mode == InputMode::ImagesT) {
      images_t one = pair;
      one.n_images = 1;
      one.image_types.resize(1);
      one.images.resize(1);
      sendBad(ch, encode(one));
      bad("images_t with LEFT only");
    } else {
      pair.images[0].utime = utime;
      publishRaw(cfg.channels.left, buf, encode(pair.images[0]));
      pair.images[0].utime = utime + 100000;
      publishRaw(cfg.channels.left, buf, encode(pair.images[0]));
      bad("left images without right partner");
    }
    // 8. NaN / inf legs, duplicated and out-of-order seq
    publishLegs(p, utime, ++leg_seq, std::numeric_limits<double>::quiet_NaN());
    publishLegs(p, utime, ++leg_seq, std::numeric_limits<double>::infinity());
    bad("NaN and inf leg readings");
    publishLegs(p, utime, ++leg_seq);  // a good reading …
    publishLegs(p, utime, leg_seq);    // … and its duplicate
    bad("duplicated leg seq");
    leg_seq += 2;
    publishLegs(p, utime + 1000, leg_seq);      // seq n+2 first …
    publishLegs(p, utime + 500, leg_seq - 1);   // … then the late n+1 (kept, inserted by utime)
    bad("out-of-order leg seq");
    (void)stop;
  }
};

}  // namespace

SynthStats runSynthPublisher(const DaemonConfig& cfg, const SynthOptions& o, lcm::LCM& lcm, const std::atomic<bool>& stop,
                             lcm::LCM* legs_lcm) {
  Publisher pub(cfg, o, lcm, legs_lcm ? *legs_lcm : lcm);
  const Pose home = cfg.platform.home;
  // Benchmark mode: render a few pairs once and cycle through them, so that the
  // publisher's own rendering does not compete with the daemon for the CPU.
  std::vector<images_t> cached;
  for (int k = 0; k < o.prerender; ++k) {
    const Pose p = synthPose(home, o, k / o.images_hz);
    pub.render(p, 0);
    pub.prerendered_pose.push_back(p);
    cached.push_back(pub.pair);
  }

  const auto t0 = std::chrono::steady_clock::now();
  const std::int64_t wall0 = wallMicros();
  const double leg_dt = 1.0 / o.legs_hz, img_dt = 1.0 / o.images_hz;
  double next_leg = 0, next_img = 0;
  std::int64_t pair_seq = 0;
  bool bad_done = !o.bad_inputs;
  double shift = 0;  // time spent on bad-input pauses (the trajectory clock excludes them)
  while (!stop.load()) {
    const double t = std::min(next_leg, next_img);
    if (t > o.duration_s) break;
    sleepUntil(t0 + std::chrono::microseconds(static_cast<std::int64_t>((t + shift) * 1e6)));
    const std::int64_t utime = wall0 + static_cast<std::int64_t>((t + shift) * 1e6);
    const Pose p = synthPose(home, o, t);
    if (next_leg <= next_img) {
      pub.publishLegs(p, utime, ++pub.leg_seq);
      next_leg += leg_dt;
      continue;
    }
    next_img += img_dt;
    ++pair_seq;
    if (!cached.empty()) {
      const std::size_t k = static_cast<std::size_t>(pair_seq - 1) % cached.size();
      images_t& m = cached[k];
      m.utime = utime;
      for (auto& im : m.images) im.utime = utime;
      pub.publishTruth(pub.prerendered_pose[k], utime, pair_seq);
      pub.publishRaw(cfg.channels.stereo, pub.buf, pub.encode(m));
    } else {
      pub.render(p, utime);
      pub.publishTruth(p, utime, pair_seq);
      pub.publishPair(utime);
    }
    ++pub.stats.pairs;
    if (!bad_done && t >= o.duration_s / 3) {
      bad_done = true;
      const auto b0 = std::chrono::steady_clock::now();
      pub.injectBadInputs(p, utime, stop);
      // A camera that stops: no images for the silence timeout + 1.5 s (legs go on), so that a
      // 1 Hz status falls into the silent time at least once.
      const double pause = cfg.camera_silent_us * 1e-6 + 1.5;
      const auto until = std::chrono::steady_clock::now() + std::chrono::microseconds(static_cast<std::int64_t>(pause * 1e6));
      while (std::chrono::steady_clock::now() < until && !stop.load()) {
        shift = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() - t;
        const std::int64_t u = wall0 + static_cast<std::int64_t>((t + shift) * 1e6);
        pub.publishLegs(p, u, ++pub.leg_seq);
        std::this_thread::sleep_for(std::chrono::microseconds(static_cast<std::int64_t>(leg_dt * 1e6)));
      }
      if (!o.quiet) spdlog::info("bad input: cameras were silent for {:.1f} s", pause);
      // A flood: 3 × the queue capacity + 5 pairs as fast as possible.
      pub.render(p, wallMicros());
      for (int k = 0; k < 3 * cfg.stereo_queue_capacity + 5 && !stop.load(); ++k) {
        const std::int64_t u = wallMicros();
        pub.pair.utime = u;
        for (auto& im : pub.pair.images) im.utime = u;
        pub.publishPair(u);
        ++pub.stats.bad;
      }
      if (!o.quiet) spdlog::info("bad input: flood of {} pairs", 3 * cfg.stereo_queue_capacity + 5);
      shift = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() - t;
      (void)b0;
    }
  }
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  pub.stats.achieved_hz = elapsed > 0 ? static_cast<double>(pub.stats.pairs) / elapsed : 0;
  return pub.stats;
}

}  // namespace stewart::daemon
