#include "daemon/calibration/session_files.hpp"

#include "common/atomic_file.hpp"
#include "kinematics/geometry_yaml.hpp"

#include <cerrno>
#include <cstring>
#include <sys/stat.h>

namespace stewart::daemon {

std::string makeDirectories(const std::string& dir) {
  std::string path;
  std::size_t pos = 0;
  while (pos != std::string::npos) {
    pos = dir.find('/', pos + 1);
    path = dir.substr(0, pos);
    if (path.empty()) continue;
    if (::mkdir(path.c_str(), 0755) != 0 && errno != EEXIST)
      return "cannot create directory " + path + ": " + std::strerror(errno);
  }
  struct stat st {};
  if (::stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) return dir + " is not a directory";
  return {};
}

std::string writeSessionFiles(const std::string& dir, const std::string& id, const Geometry& nominal,
                              const CalibrationResult& r, const std::vector<CapturedSample>& samples,
                              SessionFiles* written, const std::string& extra_json) {
  SessionFiles w;
  std::string err = makeDirectories(dir);
  if (!err.empty()) return err;
  auto put = [&](const std::string& name, const std::string& content, std::string& out) {
    if (!err.empty()) return;
    const std::string path = dir + "/" + name;
    err = writeFileAtomically(path, content);
    if (err.empty()) out = path;
  };
  put("samples.csv", samplesCsv(samples), w.samples_csv);
  put("report.json", r.reportJson(id, extra_json), w.report_json);
  put("report.txt",
      r.summary.FullReport() + "\n" + formatTable3(r.summary) + "\n" + formatTable4(r.validation) + "\n" +
          (r.accepted ? "ACCEPTED: " : "NOT ACCEPTED: ") + r.reason + "\n",
      w.report_txt);
  if (r.accepted) {
    Geometry g = r.summary.identified;
    g.name = nominal.name + "-" + id;
    if (err.empty()) {
      err = saveGeometry(dir + "/geometry.yaml", g,
                         {{"source", "identified"},
                          {"calibration_id", id},
                          {"nominal", nominal.name},
                          {"poses", std::to_string(r.n_calibration)},
                          {"held_out_poses", std::to_string(r.n_validation)}});
      if (err.empty()) w.geometry = dir + "/geometry.yaml";
    }
  }
  if (written) *written = w;
  return err;
}

}  // namespace stewart::daemon
