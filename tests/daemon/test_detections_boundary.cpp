// [D4] item 1: the pipeline split at the detections. Rendered pairs of the reference rig go, in one
// process over memq://, to a calibration daemon measuring the images and to a detect role
// (`--role detect`) whose stewart.stereo_detections_t go to a second calibration daemon with
// input.mode detections: the two daemons' poses must be bit for bit the same, through the online
// bb_T_ee warm-up (Eq. 15), for moved poses and with targets hidden. A message of other detector
// settings is refused and counted. And the comparison can fail: one detection's centre moved by one
// ulp changes the pose.
#include "daemon/coded_target_stage.hpp"
#include "daemon/daemon.hpp"
#include "daemon/detections_wire.hpp"
#include "daemon/stage_factory.hpp"
#include "daemon_test_support.hpp"
#include "rendered_source.hpp"

#include <bot_core/images_t.hpp>
#include <catch2/catch.hpp>
#include <stewart/measured_pose_t.hpp>
#include <stewart/stereo_detections_t.hpp>

#include <chrono>
#include <cmath>
#include <cstring>
#include <map>
#include <mutex>
#include <random>
#include <thread>

using namespace stewart;
using namespace stewart::daemon;
using namespace stewart::vision::test;

namespace {

template <class T, std::size_t N>
bool sameBits(const T (&a)[N], const T (&b)[N]) {
  return std::memcmp(a, b, sizeof a) == 0;
}

/// Everything a pose message says about the measurement, compared bit for bit.
bool samePose(const stewart::measured_pose_t& a, const stewart::measured_pose_t& b) {
  bool cov = true;
  for (int r = 0; r < 6; ++r) cov = cov && sameBits(a.covariance[r], b.covariance[r]);
  return a.status == b.status && a.reason == b.reason && sameBits(a.t_mm, b.t_mm) &&
         sameBits(a.angles_rad, b.angles_rad) && sameBits(a.quaternion, b.quaternion) && cov &&
         std::memcmp(&a.rms_residual_mm, &b.rms_residual_mm, sizeof(double)) == 0 && a.target_ids == b.target_ids;
}

void encodePair(const cv::Mat& l, const cv::Mat& r, std::int64_t utime, bot_core::images_t& m) {
  m.utime = utime;
  m.n_images = 2;
  m.image_types = {bot_core::images_t::LEFT, bot_core::images_t::RIGHT};
  m.images.resize(2);
  const cv::Mat* g[2] = {&l, &r};
  for (int k = 0; k < 2; ++k) {
    bot_core::image_t& img = m.images[static_cast<std::size_t>(k)];
    img.utime = utime + k;  // each camera's own exposure time travels in the detections
    img.width = g[k]->cols;
    img.height = g[k]->rows;
    img.row_stride = g[k]->cols;
    img.pixelformat = bot_core::image_t::PIXEL_FORMAT_GRAY;
    img.data.assign(g[k]->datastart, g[k]->dataend);
    img.size = static_cast<std::int32_t>(img.data.size());
    img.nmetadata = 0;
  }
}

struct Poses {
  std::mutex m;
  std::map<std::int64_t, stewart::measured_pose_t> from_images, from_detections;
  std::vector<stewart::stereo_detections_t> detections;
  std::size_t count(std::int64_t utime) {
    std::lock_guard<std::mutex> l(m);
    return from_images.count(utime) + from_detections.count(utime);
  }
};

/// The platform poses of the run: home (the bb_T_ee warm-up), then moved within ±25 mm / ±4°, then
/// home with one and with all four {aa} targets hidden.
struct Shot {
  Pose pose;
  std::set<int> hidden;
};
std::vector<Shot> shots(const ReferenceScene& s, int warmup) {
  std::vector<Shot> v;
  for (int k = 0; k < warmup; ++k) v.push_back({s.home, {}});
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < 4; ++k) {
    Pose p = s.home;
    for (int c = 0; c < 3; ++c) p.t[c] += 25 * u(rng);
    for (int c = 0; c < 3; ++c) p.angles[c] += deg2rad(4) * u(rng);
    v.push_back({p, {}});
  }
  v.push_back({s.home, {17}});
  v.push_back({s.home, {15, 16, 17, 18}});
  return v;
}

}  // namespace

TEST_CASE("detections boundary: a detect role's detections give the images' poses bit for bit, live over memq",
          "[daemon][D4]") {
  const ReferenceScene scene = makeReferenceScene("reference_layout.yaml");
  DaemonConfig images = test::memqConfig();
  images.calibration.schedule_path.reset();
  images.measurement.coded_targets.pose.bb_T_ee_frames = 3;
  images.status_period_us = 100'000;
  DaemonConfig detect = images;  // --role detect: images in, detections out on channels.detections
  DaemonConfig split = images;   // input.mode detections
  split.input_mode = InputMode::Detections;
  split.channels.pose = "POSE_FROM_DETECTIONS";
  split.channels.status = "STATUS_FROM_DETECTIONS";
  images.channels.status = "STATUS_FROM_IMAGES";

  lcm::LCM lcm("memq://");
  REQUIRE(lcm.good());
  Poses got;
  lcm.subscribe<stewart::measured_pose_t>(images.channels.pose, [&got](auto*, auto&, auto* p) {
    std::lock_guard<std::mutex> l(got.m);
    got.from_images[p->utime] = *p;
  });
  lcm.subscribe<stewart::measured_pose_t>(split.channels.pose, [&got](auto*, auto&, auto* p) {
    std::lock_guard<std::mutex> l(got.m);
    got.from_detections[p->utime] = *p;
  });
  lcm.subscribe<stewart::stereo_detections_t>(detect.channels.detections, [&got](auto*, auto&, auto* d) {
    std::lock_guard<std::mutex> l(got.m);
    got.detections.push_back(*d);
  });
  Daemon from_images(images, lcm, makeStageFactory(images));
  Daemon detector(detect, lcm, makeStageFactory(detect), nullptr, nullptr, Role::Detect);
  Daemon from_detections(split, lcm, makeStageFactory(split));
  from_images.start();
  detector.start();
  from_detections.start();
  std::atomic<bool> stop{false};
  std::thread rx([&] { from_detections.receiveLoop(stop); });  // one thread serves the shared memq LCM

  const std::vector<Shot> run = shots(scene, 4);
  bot_core::images_t msg;
  cv::Mat l, r;
  std::vector<std::int64_t> utimes;
  for (std::size_t k = 0; k < run.size(); ++k) {
    renderPair(scene, run[k].pose, run[k].hidden, 500 + k, l, r);
    const std::int64_t utime = 1'700'000'000'000'000 + static_cast<std::int64_t>(k) * 50'000;
    encodePair(l, r, utime, msg);
    lcm.publish(images.channels.stereo, &msg);
    utimes.push_back(utime);
    // One pair at a time: no queue drop can make the two paths see different pairs.
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (got.count(utime) < 2 && std::chrono::steady_clock::now() < end)
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    REQUIRE(got.count(utime) == 2);
  }

  // Detections of other settings (another polarity's digest): refused, counted, not measured.
  stewart::stereo_detections_t foreign = got.detections.front();
  foreign.utime += 10'000'000;
  foreign.settings_digest = "fnv1a64:0000000000000000";
  lcm.publish(split.channels.detections, &foreign);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  stop = true;
  rx.join();
  from_images.shutdown();
  detector.shutdown();
  from_detections.shutdown();

  int ok = 0, bit_identical = 0;
  for (const std::int64_t utime : utimes) {
    const stewart::measured_pose_t& a = got.from_images.at(utime);
    const stewart::measured_pose_t& b = got.from_detections.at(utime);
    INFO("pair at " << utime << ": " << a.reason << " / " << b.reason);
    CHECK(samePose(a, b));
    bit_identical += samePose(a, b);
    ok += a.status == stewart::measured_pose_t::STATUS_OK;
  }
  CHECK(bit_identical == static_cast<int>(utimes.size()));
  // No pose from the 3 pairs that measure bb_T_ee, nor with all {aa} hidden: the same reasons both ways.
  CHECK(ok == static_cast<int>(utimes.size()) - 3 - 1);
  CHECK(got.from_detections.count(foreign.utime) == 0);
  REQUIRE(got.detections.size() == utimes.size() + 1);  // the detect role's, and the foreign one above
  const stewart::stereo_detections_t& d = got.detections.front();
  CHECK(d.cameras[0].source == "STEWART_STEREO:LEFT");
  CHECK(d.cameras[1].exposure_utime == d.utime + 1);
  CHECK(d.cameras[0].width == 2048);
  CHECK(d.cameras[0].n >= 12);
  CHECK(d.settings_digest == detectorSettings(split).digest);

  const stewart::daemon_status_t st = from_detections.makeStatus();
  std::int64_t mismatch = -1;
  for (int i = 0; i < st.n_reasons; ++i)
    if (st.reason[static_cast<std::size_t>(i)] == "detections.settings_mismatch")
      mismatch = st.reason_count[static_cast<std::size_t>(i)];
  CHECK(mismatch == 1);
  CHECK(st.decode_errors == 1);
  CHECK(from_images.counters().frames_in.load() == static_cast<std::int64_t>(utimes.size()));
  CHECK(from_detections.counters().frames_in.load() == static_cast<std::int64_t>(utimes.size()));
}

TEST_CASE("detections boundary: the settings digest follows every detector setting, and one ulp moves the pose",
          "[daemon][D4]") {
  DaemonConfig cfg = test::memqConfig();
  const DetectorSettings ours = detectorSettings(cfg);
  CHECK(ours.digest.rfind("fnv1a64:", 0) == 0);
  DaemonConfig other = cfg;
  other.measurement.coded_targets.pose.threshold_offset += 1;
  CHECK(detectorSettings(other).digest != ours.digest);
  other = cfg;
  other.measurement.coded_targets.pose.tracking_redetect_every = 10;
  CHECK(detectorSettings(other).digest != ours.digest);

  // The same detections through the wire twice, once with one centre moved by one ulp: the pose differs,
  // so the bit-for-bit comparison above would see a lost bit.
  const ReferenceScene scene = makeReferenceScene("reference_layout.yaml");
  vision::StereoPoseOptions o = cfg.measurement.coded_targets.pose;
  o.bb_T_ee_frames = 0;  // a pose from the first pair: through {bb} directly
  const auto model = std::make_shared<const vision::StereoPoseModel>(vision::makeStereoPoseModel(scene.rig, scene.layout, o));
  CodedTargetStage detect(model), a(model), b(model);
  cv::Mat l, r;
  renderPair(scene, scene.home, {}, 77, l, r);
  Measurement m, ma, mb;
  StereoInput in{&l, &r, 1};
  in.detect_only = true;
  detect.measure(in, m);
  REQUIRE(m.status == MeasureStatus::Ok);
  stewart::stereo_detections_t msg;
  fillStereoDetections(m, 1, 1, {1, 1}, cameraSources(cfg), cfg.width, cfg.height, "coded_targets", ours.digest, msg);
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(msg.getEncodedSize()));
  msg.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  stewart::stereo_detections_t back;
  REQUIRE(back.decode(bytes.data(), 0, static_cast<int>(bytes.size())) == static_cast<int>(bytes.size()));
  std::array<vision::Detections, 2> dets;
  std::array<DetectionCounts, 2> counts;
  std::array<std::int64_t, 2> exposure{};
  std::string detail;
  REQUIRE(readStereoDetections(back, {ours.digest, ours.text, cfg.width, cfg.height}, dets, counts, exposure, detail) ==
          Reason::None);
  a.measure({nullptr, nullptr, 1, &dets, &counts}, ma);
  REQUIRE(ma.status == MeasureStatus::Ok);
  vision::TargetDetection& t = dets[0][0];
  t.ellipse_centre.x() = std::nextafter(t.ellipse_centre.x(), 1e9);
  t.centre.x() = std::nextafter(t.centre.x(), 1e9);
  b.measure({nullptr, nullptr, 1, &dets, &counts}, mb);
  REQUIRE(mb.status == MeasureStatus::Ok);
  const bool moved = std::memcmp(ma.pose.t.data(), mb.pose.t.data(), 3 * sizeof(double)) != 0 ||
                     std::memcmp(ma.pose.angles.data(), mb.pose.angles.data(), 3 * sizeof(double)) != 0 ||
                     std::memcmp(ma.covariance.data(), mb.covariance.data(), 36 * sizeof(double)) != 0;
  CHECK(moved);

  // Refusals name what differs.
  CHECK(readStereoDetections(back, {"fnv1a64:1", "x", cfg.width, cfg.height}, dets, counts, exposure, detail) ==
        Reason::DetectionsSettingsMismatch);
  CHECK(detail.find("other detector settings") != std::string::npos);
  CHECK(readStereoDetections(back, {ours.digest, ours.text, 1024, 768}, dets, counts, exposure, detail) ==
        Reason::DetectionsCalibrationMismatch);
  back.cameras[1].camera = 0;
  CHECK(readStereoDetections(back, {ours.digest, ours.text, cfg.width, cfg.height}, dets, counts, exposure, detail) ==
        Reason::DetectionsInvalid);
}

TEST_CASE("detections boundary: 20000 seeded mutations of a detections message are refused by name, never thrown",
          "[daemon][D4][bad-input]") {
  DaemonConfig cfg = test::memqConfig();
  cfg.input_mode = InputMode::Detections;
  FrameAssembler assembler(cfg);
  Measurement m;
  for (std::size_t c = 0; c < 2; ++c)
    for (int i = 0; i < 12; ++i) {
      vision::TargetDetection t;
      t.id = i + 1;
      t.centre = {100.0 + 50 * i, 200.0 + 7 * static_cast<double>(c)};
      t.has_ellipse = true;
      t.ellipse_centre = t.centre;
      m.detections[c].push_back(t);
    }
  stewart::stereo_detections_t msg;
  fillStereoDetections(m, 5, 1, {5, 6}, cameraSources(cfg), cfg.width, cfg.height, "coded_targets",
                       detectorSettings(cfg).digest, msg);
  std::vector<std::uint8_t> good(static_cast<std::size_t>(msg.getEncodedSize()));
  msg.encode(good.data(), 0, static_cast<int>(good.size()));
  std::array<vision::Detections, 2> out;
  std::array<DetectionCounts, 2> counts;
  std::int64_t utime = 0;
  REQUIRE(assembler.detections(good.data(), good.size(), out, counts, utime) == Reason::None);
  CHECK(utime == 5);
  CHECK(out[1].size() == 12);
  CHECK(assembler.exposureUtimes()[1] == 6);

  std::mt19937_64 rng(20261218);
  std::map<Reason, int> seen;
  for (int k = 0; k < 20000; ++k) {
    std::vector<std::uint8_t> b = good;
    const int flips = 1 + static_cast<int>(rng() % 4);
    for (int f = 0; f < flips; ++f) b[rng() % b.size()] = static_cast<std::uint8_t>(rng());
    if (rng() % 4 == 0) b.resize(rng() % b.size());
    Reason r = Reason::None;
    REQUIRE_NOTHROW(r = assembler.detections(b.data(), b.size(), out, counts, utime));
    ++seen[r];
    CHECK((r == Reason::None || r == Reason::DetectionsBadFingerprint || r == Reason::DetectionsTruncated ||
           r == Reason::DetectionsInvalid || r == Reason::DetectionsCalibrationMismatch ||
           r == Reason::DetectionsSettingsMismatch));
  }
  CHECK(seen[Reason::DetectionsTruncated] > 0);
  CHECK(seen[Reason::DetectionsBadFingerprint] > 0);
}
