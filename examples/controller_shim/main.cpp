// controller-shim: the bridge a lab writes between its platform controller and stewart-calibd, built on
// stewart_calib::stewart_controller_kit (kit/controller_client.hpp) against the installed package only.
//
//   controller-shim --platform /usr/share/stewart-calib/config/platforms/reference.yaml
//                   [--lcm-url URL] [--rate-hz 200] [--probe "x y z alpha beta gamma"]
//                   [--drive-legs CHANNEL] [--drive-request CHANNEL]
//
// The "drive" is the lab's own controller. Here it is reached over LCM so that stewart-sim can stand in for it:
// its encoder readings come in on --drive-legs (stewart-sim with channels.legs renamed), and a pose the shim
// accepts goes out to it on --drive-request. Replace Drive by the calls of your controller's API.
#include "kinematics/geometry_yaml.hpp"
#include "kit/controller_client.hpp"

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>

namespace {

volatile std::sig_atomic_t g_stop = 0;
void onSignal(int) { g_stop = 1; }

struct Options {
  std::string platform, lcm_url = "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304";
  std::string drive_legs = "SIM_DRIVE_LEGS", drive_request = "SIM_DRIVE_REQUEST";
  double rate_hz = 200;
  bool probe = false;
  stewart::Pose probe_pose;  // mm, rad
};

int usage(const char* why) {
  std::fprintf(stderr, "controller-shim: %s\nusage: controller-shim --platform FILE [--lcm-url URL] [--rate-hz HZ] "
                       "[--probe \"x y z alpha beta gamma\" (mm, deg)] [--drive-legs CH] [--drive-request CH]\n", why);
  return 2;
}

// The lab's controller, here stewart-sim over LCM: readings in, accepted poses out.
class Drive {
 public:
  Drive(lcm::LCM& lcm, const Options& o) : lcm_(lcm), request_channel_(o.drive_request) {
    lcm_.subscribe(o.drive_legs, &Drive::onReading, this);
  }
  void moveTo(const stewart::kit::PoseCommand& cmd) {
    stewart::pose_request_t m{};
    m.calibration_id = cmd.calibration_id;
    m.index = cmd.index;
    m.total = cmd.total;
    m.validation = cmd.validation;
    for (int k = 0; k < 3; ++k) {
      m.t_mm[k] = cmd.X.t(k);
      m.angles_rad[k] = cmd.X.angles(k);
    }
    for (int i = 0; i < stewart::kLegs; ++i) m.q_expected_mm[i] = cmd.q_target[i];
    m.leg_tolerance_mm = cmd.leg_tolerance_mm;
    m.max_speed_mm_s = cmd.max_speed_mm_s;  // the safety envelope's limits: the drive moves no faster
    m.max_angular_speed_rad_s = cmd.max_angular_speed_rad_s;
    lcm_.publish(request_channel_, &m);
  }
  /// The daemon aborted: the shim forwards no further request (a real drive would also stop its motion here).
  void stop(const std::string& why) {
    stopped_ = true;
    std::printf("shim: daemon aborted: %s — drive stopped\n", why.c_str());
    std::fflush(stdout);
  }
  bool stopped() const { return stopped_; }
  bool fresh = false;  ///< a reading arrived since the last take()
  stewart::leg_readings_t last{};

 private:
  void onReading(const lcm::ReceiveBuffer*, const std::string&, const stewart::leg_readings_t* m) {
    last = *m;
    fresh = true;
  }
  lcm::LCM& lcm_;
  std::string request_channel_;
  bool stopped_ = false;
};

void printProbe(const stewart::kit::ControllerClient& c, const Options& o) {
  const stewart::IkResult ik = c.legTargets(o.probe_pose);
  std::printf("shim: parameters applied: %s (%s, model %s); probe q_mm =",
              c.params().calibration_id.empty() ? "-" : c.params().calibration_id.c_str(),
              c.params().identified ? "identified" : "nominal", c.params().model.empty() ? "-" : c.params().model.c_str());
  for (int i = 0; i < stewart::kLegs; ++i) std::printf(" %.9f", ik.q[i]);
  std::printf("\n");
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      usage("the example controller of stewart-calib's integration kit (examples/controller_shim)");
      return 0;
    }
    if (i + 1 >= argc) return usage(("missing value after " + a).c_str());
    const std::string v = argv[++i];
    if (a == "--platform") o.platform = v;
    else if (a == "--lcm-url") o.lcm_url = v;
    else if (a == "--rate-hz") o.rate_hz = std::atof(v.c_str());
    else if (a == "--drive-legs") o.drive_legs = v;
    else if (a == "--drive-request") o.drive_request = v;
    else if (a == "--probe") {
      std::istringstream in(v);
      double x[6];
      for (double& e : x)
        if (!(in >> e)) return usage("--probe needs six numbers: x y z (mm) alpha beta gamma (deg)");
      o.probe_pose.t = stewart::Vec3(x[0], x[1], x[2]);
      o.probe_pose.angles = stewart::Vec3(x[3], x[4], x[5]) * (3.14159265358979323846 / 180.0);
      o.probe = true;
    } else return usage(("unknown option " + a).c_str());
  }
  if (o.platform.empty()) return usage("--platform FILE is required (the daemon's platform geometry)");
  if (!(o.rate_hz > 0)) return usage("--rate-hz must be > 0");

  stewart::Geometry nominal;
  try {
    nominal = stewart::loadGeometry(o.platform);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "controller-shim: %s\n", e.what());
    return 2;
  }
  lcm::LCM lcm(o.lcm_url);
  if (!lcm.good()) {
    std::fprintf(stderr, "controller-shim: cannot open LCM '%s'\n", o.lcm_url.c_str());
    return 3;
  }
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);

  Drive drive(lcm, o);
  stewart::kit::ControllerClient client(lcm, nominal);
  client.onPose([&](const stewart::kit::PoseCommand& cmd) {
    if (drive.stopped()) return std::string("the drive was stopped by the daemon's abort: restart the shim");
    drive.moveTo(cmd);  // a real shim would also refuse here, e.g. while its own interlocks are open
    std::printf("shim: pose %d/%d accepted\n", cmd.index + 1, cmd.total);
    std::fflush(stdout);
    return std::string();
  });
  client.onAbort([&](const std::string&, const std::string& why) { drive.stop(why); });
  client.onParamsApplied([&](const stewart::kit::AppliedParams&, const stewart::Geometry&) {
    if (o.probe) printProbe(client, o);
  });

  // At the shim's rate on the drive's clock: the newest reading once per period (its own utime kept).
  const auto period_us = static_cast<std::int64_t>(1e6 / o.rate_hz);
  std::int64_t next_due = 0;
  long published = 0;
  while (!g_stop) {
    client.handle(5);
    if (drive.fresh && drive.last.utime >= next_due) {
      client.publishLegs(drive.last.utime, Eigen::Map<const stewart::LegVector>(drive.last.q_mm), drive.last.controller_state);
      next_due = next_due + period_us > drive.last.utime ? next_due + period_us : drive.last.utime + period_us;
      ++published;
    }
    drive.fresh = false;
  }
  std::printf("shim: %ld readings published, %d requests obeyed, %d refused, %d parameter sets applied%s%s\n", published,
              client.obeyed(), client.refused(), client.paramsApplied(), client.message().empty() ? "" : "; last: ",
              client.message().c_str());
  return 0;
}
