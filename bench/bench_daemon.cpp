// bench_daemon: image-in → pose-out latency, drops, highest sustained rate and RSS
// of the real stewart-calibd over udpm (acceptance 4 of issue [D1]). Run inside
// scripts/netns-run:
//
//   scripts/netns-run build/bin/bench_daemon --daemon build/bin/stewart-calibd-testrig
//       --config build/tests/fixtures/dots_rig/rig.yaml
//
// The stand-in dots rig (tests/fixtures/dots_rig): stewart-calibd-testrig is stewart-calibd with its fast
// `dots` stage registered, so that the figures are those of the daemon's path, not of a detector.
//
// The daemon runs as its own process. This process publishes pre-rendered
// 2 × 2048×1536 GRAY stereo pairs of 16 dots (bot_core.images_t, encoded once,
// utime stamped just before each publish) and leg readings at 200 Hz, and
// receives the measured poses: latency = receipt of the pose − the pair's utime
// (both wall clock of this machine). Drops = pairs published − poses received
// (the daemon's own queue drops are read from its status). RSS = VmRSS of the
// daemon each second. With --lcm-url memq:// the same pipeline (stewart::daemon::
// Daemon) runs inside this process without UDP: the capacity of the daemon itself.
#include "daemon/config.hpp"
#include "daemon/daemon.hpp"
#include "daemon/stage_factory.hpp"
#include "common/config_error.hpp"
#include "kinematics/inverse_kinematics.hpp"
#include "tests/fixtures/dots_rig/dot_rig.hpp"
#include "tests/fixtures/dots_rig/synth_publisher.hpp"

#include <CLI/CLI.hpp>
#include <bot_core/images_t.hpp>
#include <lcm/lcm-cpp.hpp>
#include <spdlog/spdlog.h>
#include <stewart/daemon_status_t.hpp>
#include <stewart/leg_readings_t.hpp>
#include <stewart/measured_pose_t.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <mutex>
#include <pthread.h>
#include <sched.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

extern char** environ;

using namespace stewart;
using namespace stewart::daemon;
using namespace stewart::dots_rig;

namespace {

struct Receiver {
  std::mutex m;
  std::vector<double> latency_ms;
  std::int64_t poses = 0, ok = 0;
  stewart::daemon_status_t last_status, last_busy_status;  ///< latest; latest with samples in its period
  bool have_status = false, have_busy = false;
  void onPose(const lcm::ReceiveBuffer*, const std::string&, const stewart::measured_pose_t* p) {
    const double l = static_cast<double>(wallMicros() - p->utime) * 1e-3;
    std::lock_guard<std::mutex> lock(m);
    latency_ms.push_back(l);
    ++poses;
    ok += p->status == stewart::measured_pose_t::STATUS_OK ? 1 : 0;
  }
  void onStatus(const lcm::ReceiveBuffer*, const std::string&, const stewart::daemon_status_t* s) {
    std::lock_guard<std::mutex> lock(m);
    last_status = *s;
    have_status = true;
    if (s->n_stages > 0 && s->stage_samples.back() > 0) {
      last_busy_status = *s;
      have_busy = true;
    }
  }
};

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const auto k = static_cast<std::size_t>(std::min<double>(static_cast<double>(v.size() - 1), std::ceil(p * static_cast<double>(v.size())) - 1));
  return v[k];
}

long rssKiB(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  return -1;
}

/// Udp RcvbufErrors of this network namespace (/proc/net/snmp): datagrams the kernel
/// dropped because a socket's receive buffer was full.
long long udpRcvbufErrors() {
  std::ifstream in("/proc/net/snmp");
  std::string head, vals, line;
  while (std::getline(in, line)) {
    if (line.rfind("Udp:", 0) != 0) continue;
    if (head.empty()) head = line;
    else vals = line;
  }
  std::istringstream h(head), v(vals);
  std::string k, x;
  while (h >> k && v >> x)
    if (k == "RcvbufErrors") return std::stoll(x);
  return -1;
}

void putUtime(std::vector<std::uint8_t>& msg, std::int64_t utime) {
  // images_t encoding: 8-byte fingerprint, then utime as a big-endian int64.
  auto u = static_cast<std::uint64_t>(utime);
  for (int i = 0; i < 8; ++i) msg[static_cast<std::size_t>(8 + i)] = static_cast<std::uint8_t>(u >> (56 - 8 * i));
}

struct PhaseResult {
  double hz = 0, seconds = 0;
  std::int64_t sent = 0, received = 0, ok = 0, daemon_dropped = 0, daemon_in = 0;
  long long rcvbuf_errors = 0;
  double p50 = 0, p99 = 0, max = 0;
  std::vector<long> rss_kib;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bench_daemon: latency, drops, sustained rate and RSS of stewart-calibd (run inside scripts/netns-run)"};
  std::string daemon_path, config_path, url = "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304";
  double base_hz = 20, base_s = 60, sweep_s = 10;
  std::vector<double> sweep = {30, 40, 50, 60};
  int prerender = 24;
  int rt = 0;
  app.add_option("--daemon", daemon_path, "stewart-calibd-testrig binary")->required();
  app.add_option("--config", config_path, "its configuration, with the dots stage")->required();
  app.add_option("--lcm-url", url, "udpm URL (inside the netns)");
  app.add_option("--hz", base_hz, "rate of the first phase");
  app.add_option("--seconds", base_s, "length of the first phase (RSS flatness is judged over it)");
  app.add_option("--sweep", sweep, "rates of the sustained-rate sweep (0: none)");
  app.add_option("--sweep-seconds", sweep_s, "length of each sweep phase");
  app.add_option("--prerender", prerender, "distinct pairs rendered once and cycled");
  app.add_option("--realtime-priority", rt,
                 "SCHED_FIFO priority for the daemon's receive/worker threads (passed on) and for this process's "
                 "publisher and receiver threads (0 = normal scheduling)");
  CLI11_PARSE(app, argc, argv);
  const bool memq = url.rfind("memq://", 0) == 0;  // in-process: the daemon's pipeline without UDP
  if (!memq && (std::getenv("STEWART_IN_NETNS") == nullptr || std::string(std::getenv("STEWART_IN_NETNS")) != "1")) {
    std::fprintf(stderr, "bench_daemon: run inside scripts/netns-run (udpm must stay on a private loopback)\n");
    return 2;
  }
  DotsRigConfig dots_rig;
  try {
    dots_rig = loadDotsRigConfig(config_path);
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "bench_daemon: %s\n", e.what());
    return 2;
  }
  DaemonConfig& cfg = dots_rig.daemon;

  // Pre-render and pre-encode the pairs (seeded trajectory of the synthetic rig).
  const DotRig rig = makeDotRig(dots_rig.dots);
  const cv::Mat bg = makeBackground(cfg.width, cfg.height, 1);
  SynthOptions so;
  std::vector<std::vector<std::uint8_t>> encoded;
  std::vector<Pose> poses;
  {
    bot_core::images_t pair;
    pair.n_images = 2;
    pair.image_types = {bot_core::images_t::LEFT, bot_core::images_t::RIGHT};
    pair.images.resize(2);
    cv::Mat g(cfg.height, cfg.width, CV_8UC1);
    for (int k = 0; k < prerender; ++k) {
      const Pose p = synthPose(cfg.platform.home, so, k / base_hz);
      for (int c = 0; c < 2; ++c) {
        renderDots(rig, c, p, bg, g);
        auto& im = pair.images[static_cast<std::size_t>(c)];
        im.width = g.cols;
        im.height = g.rows;
        im.row_stride = g.cols;
        im.pixelformat = bot_core::image_t::PIXEL_FORMAT_GRAY;
        im.data.assign(g.datastart, g.dataend);
        im.size = static_cast<std::int32_t>(im.data.size());
        im.nmetadata = 0;
      }
      std::vector<std::uint8_t> buf(static_cast<std::size_t>(pair.getEncodedSize()));
      pair.encode(buf.data(), 0, static_cast<int>(buf.size()));
      encoded.push_back(std::move(buf));
      poses.push_back(p);
    }
  }
  std::printf("stereo message: %zu bytes (2 × %d×%d GRAY, 16 dots each), %d distinct pairs\n", encoded[0].size(),
              cfg.width, cfg.height, prerender);

  // Start the daemon: a process on udpm, or the same pipeline in this process on memq://.
  pid_t pid = 0;
  std::unique_ptr<lcm::LCM> pub_owner, sub_owner;
  std::unique_ptr<Daemon> inproc;
  std::thread inproc_rx;
  std::atomic<bool> inproc_stop{false};
  auto realtime = [rt] {
    if (rt <= 0) return;
    sched_param p{};
    p.sched_priority = rt;
    if (pthread_setschedparam(pthread_self(), SCHED_FIFO, &p) != 0)
      std::fprintf(stderr, "bench_daemon: SCHED_FIFO refused; measuring with normal scheduling\n");
  };
  if (memq) {
    pub_owner = std::make_unique<lcm::LCM>("memq://");
    cfg.lcm_url = "memq://";
    cfg.receive_priority = cfg.worker_priority = rt;
    spdlog::set_level(spdlog::level::err);
    inproc = std::make_unique<Daemon>(cfg, *pub_owner, makeStageFactory(cfg));
    inproc->start();
    inproc_rx = std::thread([&] { inproc->receiveLoop(inproc_stop); });
    pid = getpid();
  } else {
    std::vector<std::string> args = {daemon_path, "--config", config_path, "--lcm-url", url, "--log-level", "warn",
                                     "--realtime-priority", std::to_string(rt)};
    std::vector<char*> argvv;
    for (auto& a : args) argvv.push_back(a.data());
    argvv.push_back(nullptr);
    if (posix_spawn(&pid, daemon_path.c_str(), nullptr, nullptr, argvv.data(), environ) != 0) {
      std::perror("bench_daemon: posix_spawn");
      return 1;
    }
    pub_owner = std::make_unique<lcm::LCM>(url);
    sub_owner = std::make_unique<lcm::LCM>(url);
    if (!pub_owner->good() || !sub_owner->good()) {
      std::fprintf(stderr, "bench_daemon: cannot open LCM %s\n", url.c_str());
      kill(pid, SIGTERM);
      return 3;
    }
  }
  lcm::LCM& pub = *pub_owner;
  lcm::LCM& sub = memq ? *pub_owner : *sub_owner;  // memq: the daemon's receive thread dispatches to us too
  Receiver rx;
  sub.subscribe(cfg.channels.pose, &Receiver::onPose, &rx);
  sub.subscribe(cfg.channels.status, &Receiver::onStatus, &rx);
  std::atomic<bool> stop{false};
  std::thread rx_thread([&] {
    if (memq) return;
    realtime();
    while (!stop.load()) sub.handleTimeout(50);
  });
  realtime();  // the publisher (this thread)
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // daemon start-up

  std::int64_t leg_seq = 0;
  auto runPhase = [&](double hz, double seconds) {
    PhaseResult r;
    r.hz = hz;
    r.seconds = seconds;
    {
      std::lock_guard<std::mutex> lock(rx.m);
      rx.latency_ms.clear();
      rx.poses = rx.ok = 0;
    }
    std::int64_t dropped0 = 0, in0 = 0;
    {
      std::lock_guard<std::mutex> lock(rx.m);
      dropped0 = rx.have_status ? rx.last_status.frames_dropped : 0;
      in0 = rx.have_status ? rx.last_status.image_messages_in : 0;
    }
    const long long rcvbuf0 = udpRcvbufErrors();
    const auto t0 = std::chrono::steady_clock::now();
    const double leg_dt = 1.0 / 200.0, img_dt = 1.0 / hz;
    double next_leg = 0, next_img = 0, next_rss = 1.0;
    while (true) {
      const double t = std::min(next_leg, next_img);
      if (t >= seconds) break;
      std::this_thread::sleep_until(t0 + std::chrono::microseconds(static_cast<std::int64_t>(t * 1e6)));
      const std::size_t k = static_cast<std::size_t>(r.sent) % encoded.size();
      if (next_leg <= next_img) {
        stewart::leg_readings_t m{};
        m.utime = wallMicros();
        m.seq = ++leg_seq;
        const IkResult ik = inverseKinematics(cfg.platform, poses[k]);
        for (int i = 0; i < 6; ++i) m.q_mm[i] = ik.q(i);
        pub.publish(cfg.channels.legs, &m);
        next_leg += leg_dt;
      } else {
        putUtime(encoded[k], wallMicros());
        pub.publish(cfg.channels.stereo, encoded[k].data(), static_cast<unsigned>(encoded[k].size()));
        ++r.sent;
        next_img += img_dt;
      }
      if (t >= next_rss) {
        r.rss_kib.push_back(rssKiB(pid));
        next_rss += 1.0;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1200));  // last poses + one status tick
    r.rcvbuf_errors = udpRcvbufErrors() - rcvbuf0;
    std::lock_guard<std::mutex> lock(rx.m);
    r.received = rx.poses;
    r.ok = rx.ok;
    r.p50 = percentile(rx.latency_ms, 0.50);
    r.p99 = percentile(rx.latency_ms, 0.99);
    r.max = rx.latency_ms.empty() ? 0 : *std::max_element(rx.latency_ms.begin(), rx.latency_ms.end());
    r.daemon_dropped = (rx.have_status ? rx.last_status.frames_dropped : 0) - dropped0;
    r.daemon_in = (rx.have_status ? rx.last_status.image_messages_in : 0) - in0;
    return r;
  };
  auto print = [](const PhaseResult& r) {
    std::printf("%6.1f Hz %5.0f s: pairs sent %5lld, reached the daemon %5lld, poses back %5lld (ok %5lld), "
                "lost %4lld, daemon queue drops %lld, kernel UDP RcvbufErrors %lld; latency p50 %6.2f ms p99 %6.2f ms "
                "max %6.2f ms\n",
                r.hz, r.seconds, static_cast<long long>(r.sent), static_cast<long long>(r.daemon_in),
                static_cast<long long>(r.received), static_cast<long long>(r.ok), static_cast<long long>(r.sent - r.received),
                static_cast<long long>(r.daemon_dropped), r.rcvbuf_errors, r.p50, r.p99, r.max);
    std::fflush(stdout);
  };

  const PhaseResult base = runPhase(base_hz, base_s);
  print(base);
  if (base.rss_kib.size() > 6) {
    const auto first = base.rss_kib.begin() + 5;  // after 5 s of warm-up
    const long lo = *std::min_element(first, base.rss_kib.end()), hi = *std::max_element(first, base.rss_kib.end());
    std::printf("daemon RSS (1 Hz samples) over %zu s after 5 s warm-up: min %.1f MiB max %.1f MiB, spread %.2f MiB "
                "(start %.1f MiB)\n",
                base.rss_kib.size() - 5, lo / 1024.0, hi / 1024.0, (hi - lo) / 1024.0, base.rss_kib.front() / 1024.0);
    // Trend: least-squares slope, and the minimum of each 10 s window (an in-flight 6.3 MB
    // reassembly buffer of LCM makes single samples jump by up to one message).
    const auto n = static_cast<double>(base.rss_kib.end() - first);
    double sx = 0, sy = 0, sxx = 0, sxy = 0, x = 0;
    for (auto it = first; it != base.rss_kib.end(); ++it, x += 1) {
      sx += x; sy += static_cast<double>(*it); sxx += x * x; sxy += x * static_cast<double>(*it);
    }
    const double slope = (n * sxy - sx * sy) / std::max(1e-9, n * sxx - sx * sx);  // KiB per s
    std::printf("daemon RSS trend: %+.3f MiB/min; 10 s window minima:", slope * 60 / 1024.0);
    for (auto it = first; it < base.rss_kib.end(); it += 10)
      std::printf(" %.1f", *std::min_element(it, std::min(it + 10, base.rss_kib.end())) / 1024.0);
    std::printf(" MiB\n");
  }
  double sustained = base.sent == base.received && base.daemon_dropped == 0 ? base_hz : 0;
  for (double hz : sweep) {  // every rate is tried (a loss at one rate may come from a load peak)
    if (hz <= 0) continue;
    const PhaseResult r = runPhase(hz, sweep_s);
    print(r);
    if (r.sent == r.received && r.daemon_dropped == 0) sustained = std::max(sustained, hz);
  }
  std::printf("highest sustained rate without drops: %.0f Hz (of the rates tried)\n", sustained);
  {
    std::lock_guard<std::mutex> lock(rx.m);
    if (rx.have_busy) {
      const auto& s = rx.last_busy_status;
      std::printf("daemon status stages (last period with pairs):");
      for (int i = 0; i < s.n_stages; ++i)
        std::printf(" %s p50 %.2f/p99 %.2f ms;", s.stage[static_cast<std::size_t>(i)].c_str(),
                    s.latency_p50_us[static_cast<std::size_t>(i)] * 1e-3, s.latency_p99_us[static_cast<std::size_t>(i)] * 1e-3);
      std::printf("\n");
    }
  }
  const auto ts = std::chrono::steady_clock::now();
  if (memq) {
    inproc_stop = true;
    inproc_rx.join();
    inproc->shutdown();
    std::printf("in-process pipeline stopped in %.0f ms\n",
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - ts).count());
  } else {
    kill(pid, SIGTERM);
    int st = 0;
    waitpid(pid, &st, 0);
    std::printf("daemon stopped %.0f ms after SIGTERM, exit code %d\n",
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - ts).count(),
                WIFEXITED(st) ? WEXITSTATUS(st) : -1);
  }
  stop = true;
  rx_thread.join();
  return 0;
}
