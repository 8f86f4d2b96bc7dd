#include "kinematics/dataset.hpp"

#include "kinematics/config_error.hpp"
#include "kinematics/yaml_util.hpp"

#include <array>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <map>
#include <sstream>

namespace stewart {

namespace {

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream is(line);
  while (std::getline(is, cell, ',')) {
    const auto b = cell.find_first_not_of(" \t\r");
    const auto e = cell.find_last_not_of(" \t\r");
    out.push_back(b == std::string::npos ? "" : cell.substr(b, e - b + 1));
  }
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

[[noreturn]] void fail(const std::string& name, int line, const std::string& col, const std::string& what) {
  std::ostringstream os;
  os << name << ":" << line << ": " << (col.empty() ? "" : col + ": ") << what;
  throw ConfigError(os.str());
}

}  // namespace

Dataset parseDataset(const std::string& text, const std::string& name) {
  Dataset d;
  std::istringstream in(text);
  std::string line;
  int lineno = 0;
  std::map<std::string, int> col;
  bool have_header = false, angles_deg = true;
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    const auto cells = splitCsv(line);
    if (!have_header) {
      for (std::size_t k = 0; k < cells.size(); ++k) {
        if (col.count(cells[k])) fail(name, lineno, cells[k], "column appears twice in the header");
        col[cells[k]] = static_cast<int>(k);
      }
      const bool deg = col.count("alpha_deg") && col.count("beta_deg") && col.count("gamma_deg");
      const bool rad = col.count("alpha_rad") && col.count("beta_rad") && col.count("gamma_rad");
      if (!deg && !rad)
        fail(name, lineno, "", "header needs alpha_deg,beta_deg,gamma_deg (or alpha_rad,beta_rad,gamma_rad)");
      angles_deg = deg;
      for (const char* c : {"q1_mm", "q2_mm", "q3_mm", "q4_mm", "q5_mm", "q6_mm", "x_mm", "y_mm", "z_mm"})
        if (!col.count(c)) fail(name, lineno, c, "required column missing from the header");
      have_header = true;
      continue;
    }
    if (cells.size() != col.size())
      fail(name, lineno, "",
           "row has " + std::to_string(cells.size()) + " cells, the header has " + std::to_string(col.size()));
    auto num = [&](const std::string& c) {
      const std::string& s = cells[col.at(c)];
      char* end = nullptr;
      const double v = std::strtod(s.c_str(), &end);
      if (s.empty() || end != s.c_str() + s.size()) fail(name, lineno, c, "not a number: '" + s + "'");
      if (!std::isfinite(v)) fail(name, lineno, c, "value must be finite, got '" + s + "'");
      return v;
    };
    Sample s;
    for (int i = 0; i < kLegs; ++i) s.q[i] = num("q" + std::to_string(i + 1) + "_mm");
    s.measured.t = Vec3(num("x_mm"), num("y_mm"), num("z_mm"));
    const char* suffix = angles_deg ? "_deg" : "_rad";
    const double f = angles_deg ? M_PI / 180.0 : 1.0;
    s.measured.angles = Vec3(num(std::string("alpha") + suffix), num(std::string("beta") + suffix),
                             num(std::string("gamma") + suffix)) * f;
    if (col.count("sigma_pos_mm") && col.count("sigma_ang_deg")) {
      const double sp = num("sigma_pos_mm"), so = num("sigma_ang_deg") * M_PI / 180.0;
      if (!(sp > 0) || !(so > 0)) fail(name, lineno, "sigma_pos_mm", "sigmas must be > 0");
      Vec6 v;
      v << Vec3::Constant(sp * sp), Vec3::Constant(so * so);
      s.covariance = v.asDiagonal();
      s.has_covariance = true;
    }
    std::string set = col.count("set") ? cells[col.at("set")] : "calibration";
    if (set.empty() || set == "calibration") d.calibration.push_back(s);
    else if (set == "validation") d.validation.push_back(s);
    else fail(name, lineno, "set", "must be 'calibration' or 'validation', got '" + set + "'");
  }
  if (!have_header) fail(name, lineno, "", "no header row found (empty dataset?)");
  return d;
}

Dataset loadDataset(const std::string& path) {
  return parseDataset(yaml::readTextFile(path), path);
}

std::string datasetToCsv(const Dataset& d) {
  std::ostringstream os;
  os << std::setprecision(17);
  os << "q1_mm,q2_mm,q3_mm,q4_mm,q5_mm,q6_mm,x_mm,y_mm,z_mm,alpha_deg,beta_deg,gamma_deg,set\n";
  auto rows = [&](const std::vector<Sample>& v, const char* set) {
    for (const Sample& s : v) {
      for (int i = 0; i < kLegs; ++i) os << s.q[i] << ",";
      os << s.measured.t[0] << "," << s.measured.t[1] << "," << s.measured.t[2] << ",";
      for (int k = 0; k < 3; ++k) os << rad2deg(s.measured.angles[k]) << ",";
      os << set << "\n";
    }
  };
  rows(d.calibration, "calibration");
  rows(d.validation, "validation");
  return os.str();
}

}  // namespace stewart
