#include "kinematics/schedule_io.hpp"

#include "common/yaml_util.hpp"

#include <iomanip>
#include <sstream>

namespace stewart {

namespace {

void emitPoses(std::ostringstream& os, const char* key, const std::vector<Pose>& poses) {
  os << key << ":" << (poses.empty() ? " []" : "") << "\n";
  for (const Pose& p : poses) {
    os << "  - [" << p.t[0] << ", " << p.t[1] << ", " << p.t[2] << ", " << rad2deg(p.angles[0]) << ", "
       << rad2deg(p.angles[1]) << ", " << rad2deg(p.angles[2]) << "]\n";
  }
}

std::vector<Pose> readPoses(const yaml::Ctx& top, const char* key, bool required) {
  std::vector<Pose> out;
  if (!required && !top.has(key)) return out;
  const yaml::Ctx c = top.child(key);
  if (!c.node.IsSequence()) c.fail("expected a list of [x_mm, y_mm, z_mm, alpha_deg, beta_deg, gamma_deg]");
  for (std::size_t i = 0; i < c.node.size(); ++i) {
    const auto v = c.at(i).numbers(6);
    out.push_back(Pose{Vec3(v[0], v[1], v[2]), Vec3(v[3], v[4], v[5]) * (M_PI / 180.0)});
  }
  return out;
}

}  // namespace

std::string scheduleToYaml(const Schedule& s) {
  std::ostringstream os;
  os << std::setprecision(12);
  os << "# stewart-calib measurement schedule (paper §3, Fig. 2)\n";
  if (!s.generator.empty()) os << "# " << s.generator << "\n";
  os << "platform: \"" << s.platform << "\"\n";
  os << "pose_format: [x_mm, y_mm, z_mm, alpha_deg, beta_deg, gamma_deg]  # pose of {A} in {B}\n";
  emitPoses(os, "calibration_poses", s.calibration);
  emitPoses(os, "validation_poses", s.validation);
  return os.str();
}

std::string scheduleToCsv(const Schedule& s) {
  std::ostringstream os;
  os << std::setprecision(12);
  os << "index,set,x_mm,y_mm,z_mm,alpha_deg,beta_deg,gamma_deg\n";
  int k = 0;
  auto rows = [&](const std::vector<Pose>& v, const char* set) {
    for (const Pose& p : v)
      os << k++ << "," << set << "," << p.t[0] << "," << p.t[1] << "," << p.t[2] << "," << rad2deg(p.angles[0]) << ","
         << rad2deg(p.angles[1]) << "," << rad2deg(p.angles[2]) << "\n";
  };
  rows(s.calibration, "calibration");
  rows(s.validation, "validation");
  return os.str();
}

Schedule parseSchedule(const std::string& text, const std::string& name) {
  const yaml::Ctx top = yaml::loadString(text, name);
  Schedule s;
  if (top.has("platform")) s.platform = top.child("platform").string();
  top.has("pose_format");  // written by scheduleToYaml for the reader; the format is fixed
  s.calibration = readPoses(top, "calibration_poses", true);
  s.validation = readPoses(top, "validation_poses", false);
  if (s.calibration.empty()) top.child("calibration_poses").fail("the schedule has no calibration poses");
  yaml::warnKeys(top);
  return s;
}

Schedule loadSchedule(const std::string& path) { return parseSchedule(yaml::readTextFile(path), path); }

}  // namespace stewart
