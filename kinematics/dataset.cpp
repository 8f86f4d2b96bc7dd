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

/// A decimal floating-point literal: [+-] digits [. digits] [(e|E) [+-] digits].
/// strtod alone would also take hexadecimal ("0x10" = 16), "inf" and "nan".
bool isDecimal(const std::string& s) {
  std::size_t i = 0, n = s.size();
  auto digits = [&] {
    const std::size_t b = i;
    while (i < n && s[i] >= '0' && s[i] <= '9') ++i;
    return i - b;
  };
  if (i < n && (s[i] == '+' || s[i] == '-')) ++i;
  std::size_t mant = digits();
  if (i < n && s[i] == '.') {
    ++i;
    mant += digits();
  }
  if (mant == 0) return false;
  if (i < n && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < n && (s[i] == '+' || s[i] == '-')) ++i;
    if (digits() == 0) return false;
  }
  return i == n;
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
  int lineno = 0, row = 0;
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
      const bool parsed = !s.empty() && end == s.c_str() + s.size();
      if (parsed && !std::isfinite(v)) fail(name, lineno, c, "value must be finite, got '" + s + "'");
      if (!isDecimal(s)) fail(name, lineno, c, "not a decimal number: '" + s + "'");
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
    // Per-axis σ (the daemon's samples.csv) or one σ for positions / angles.
    static const char* axis_cols[6] = {"sigma_x_mm",      "sigma_y_mm",     "sigma_z_mm",
                                       "sigma_alpha_deg", "sigma_beta_deg", "sigma_gamma_deg"};
    bool per_axis = true;
    for (const char* c : axis_cols) per_axis = per_axis && col.count(c);
    const bool shared = col.count("sigma_pos_mm") && col.count("sigma_ang_deg");
    if (per_axis || shared) {
      Vec6 sd;
      for (int k = 0; k < 6; ++k) {
        const char* c = per_axis ? axis_cols[k] : (k < 3 ? "sigma_pos_mm" : "sigma_ang_deg");
        sd[k] = num(c) * (k < 3 ? 1.0 : M_PI / 180.0);
        if (sd[k] < 0) fail(name, lineno, c, "sigma must be >= 0");
      }
      // A zero σ (e.g. a single captured frame) gives no covariance: the sample
      // then uses --sigma-mm / --sigma-deg like a dataset without σ columns.
      s.has_covariance = (sd.array() > 0).all();
      if (s.has_covariance) s.covariance = sd.cwiseAbs2().asDiagonal();
    }
    std::string set = col.count("set") ? cells[col.at("set")] : "calibration";
    if (set.empty() || set == "calibration") {
      d.calibration.push_back(s);
      d.calibration_rows.push_back(row);
    } else if (set == "validation") {
      d.validation.push_back(s);
      d.validation_rows.push_back(row);
    } else {
      fail(name, lineno, "set", "must be 'calibration' or 'validation', got '" + set + "'");
    }
    ++row;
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
