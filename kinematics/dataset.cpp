#include "kinematics/dataset.hpp"

#include "common/config_error.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <sstream>

namespace stewart {

namespace {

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

/// Reads a dataset one line at a time (a file is never held in memory as a whole).
class DatasetReader {
 public:
  DatasetReader(const std::string& name, const DatasetLimits& limits) : name_(name), limits_(limits) {}

  void line(std::string text) {
    ++lineno_;
    if (!text.empty() && text.back() == '\r') text.pop_back();
    const auto first = text.find_first_not_of(" \t");
    if (first == std::string::npos || text[first] == '#') return;
    splitCsv(text, cells_);
    if (!have_header_) return header();
    if (static_cast<std::size_t>(row_) >= limits_.max_rows)
      fail(name_, lineno_, "",
           "more than " + std::to_string(limits_.max_rows) + " data rows, the limit (identification keeps every row "
           "in memory); " + limits_.raise());
    sample();
  }

  Dataset finish() {
    if (!have_header_) fail(name_, lineno_, "", "no header row found (empty dataset?)");
    return std::move(d_);
  }

 private:
  static void splitCsv(const std::string& line, std::vector<std::string>& out) {
    out.clear();
    std::size_t b = 0;
    for (;;) {
      const std::size_t e = std::min(line.find(',', b), line.size());
      const auto lo = line.find_first_not_of(" \t\r", b);
      const auto hi = line.find_last_not_of(" \t\r", e == 0 ? 0 : e - 1);
      out.push_back(lo == std::string::npos || lo >= e || hi == std::string::npos || hi < lo
                        ? std::string()
                        : line.substr(lo, hi - lo + 1));
      if (e >= line.size()) break;
      b = e + 1;
    }
  }

  void header() {
    std::map<std::string, int> col;
    for (std::size_t k = 0; k < cells_.size(); ++k) {
      if (col.count(cells_[k])) fail(name_, lineno_, cells_[k], "column appears twice in the header");
      col[cells_[k]] = static_cast<int>(k);
    }
    const bool deg = col.count("alpha_deg") && col.count("beta_deg") && col.count("gamma_deg");
    const bool rad = col.count("alpha_rad") && col.count("beta_rad") && col.count("gamma_rad");
    if (!deg && !rad)
      fail(name_, lineno_, "", "header needs alpha_deg,beta_deg,gamma_deg (or alpha_rad,beta_rad,gamma_rad)");
    angles_deg_ = deg;
    const std::string suffix = deg ? "_deg" : "_rad";
    const std::string pose_cols[12] = {"q1_mm", "q2_mm", "q3_mm", "q4_mm", "q5_mm", "q6_mm", "x_mm", "y_mm", "z_mm",
                                       "alpha" + suffix, "beta" + suffix, "gamma" + suffix};
    for (int k = 0; k < 12; ++k) {
      if (!col.count(pose_cols[k])) fail(name_, lineno_, pose_cols[k], "required column missing from the header");
      pose_[k] = {pose_cols[k], col.at(pose_cols[k])};
    }
    // Per-axis σ (the daemon's samples.csv) or one σ for positions / angles.
    static const char* axis_cols[6] = {"sigma_x_mm", "sigma_y_mm", "sigma_z_mm", "sigma_alpha_deg", "sigma_beta_deg",
                                       "sigma_gamma_deg"};
    bool per_axis = true;
    for (const char* c : axis_cols) per_axis = per_axis && col.count(c);
    const bool shared = col.count("sigma_pos_mm") && col.count("sigma_ang_deg");
    has_sigma_ = per_axis || shared;
    for (int k = 0; k < 6 && has_sigma_; ++k) {
      const char* c = per_axis ? axis_cols[k] : (k < 3 ? "sigma_pos_mm" : "sigma_ang_deg");
      sigma_[k] = {c, col.at(c)};
    }
    set_col_ = col.count("set") ? col.at("set") : -1;
    n_cols_ = col.size();
    have_header_ = true;
  }

  double num(const std::pair<std::string, int>& c) const {
    const std::string& s = cells_[static_cast<std::size_t>(c.second)];
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    const bool parsed = !s.empty() && end == s.c_str() + s.size();
    if (parsed && !std::isfinite(v)) fail(name_, lineno_, c.first, "value must be finite, got '" + s + "'");
    if (!isDecimal(s)) fail(name_, lineno_, c.first, "not a decimal number: '" + s + "'");
    if (!std::isfinite(v)) fail(name_, lineno_, c.first, "value must be finite, got '" + s + "'");
    return v;
  }

  void sample() {
    if (cells_.size() != n_cols_)
      fail(name_, lineno_, "",
           "row has " + std::to_string(cells_.size()) + " cells, the header has " + std::to_string(n_cols_));
    Sample s;
    for (int i = 0; i < kLegs; ++i) s.q[i] = num(pose_[i]);
    s.measured.t = Vec3(num(pose_[6]), num(pose_[7]), num(pose_[8]));
    const double f = angles_deg_ ? M_PI / 180.0 : 1.0;
    s.measured.angles = Vec3(num(pose_[9]), num(pose_[10]), num(pose_[11])) * f;
    if (has_sigma_) {
      Vec6 sd;
      for (int k = 0; k < 6; ++k) {
        sd[k] = num(sigma_[k]) * (k < 3 ? 1.0 : M_PI / 180.0);
        if (sd[k] < 0) fail(name_, lineno_, sigma_[k].first, "sigma must be >= 0");
      }
      // A zero σ (e.g. a single captured frame) gives no covariance: the sample
      // then uses --sigma-mm / --sigma-deg like a dataset without σ columns.
      s.has_covariance = (sd.array() > 0).all();
      if (s.has_covariance) s.covariance = sd.cwiseAbs2().asDiagonal();
    }
    const std::string set = set_col_ >= 0 ? cells_[static_cast<std::size_t>(set_col_)] : "calibration";
    if (set.empty() || set == "calibration") {
      d_.calibration.push_back(s);
      d_.calibration_rows.push_back(row_);
    } else if (set == "validation") {
      d_.validation.push_back(s);
      d_.validation_rows.push_back(row_);
    } else {
      fail(name_, lineno_, "set", "must be 'calibration' or 'validation', got '" + set + "'");
    }
    ++row_;
  }

  std::string name_;
  DatasetLimits limits_;
  Dataset d_;
  std::vector<std::string> cells_;
  int lineno_ = 0, row_ = 0, set_col_ = -1;
  std::size_t n_cols_ = 0;
  bool have_header_ = false, angles_deg_ = true, has_sigma_ = false;
  std::pair<std::string, int> pose_[12], sigma_[6];
};

}  // namespace

Dataset parseDataset(const std::string& text, const std::string& name, const DatasetLimits& limits) {
  DatasetReader r(name, limits);
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) r.line(std::move(line));
  return r.finish();
}

Dataset loadDataset(const std::string& path, const DatasetLimits& limits) {
  std::error_code ec;
  const auto bytes = std::filesystem::file_size(path, ec);
  if (!ec && bytes > limits.maxBytes())
    throw ConfigError(path + ": " + std::to_string(bytes) + " bytes, more than the " +
                      std::to_string(limits.maxBytes()) + " bytes allowed for " + std::to_string(limits.max_rows) +
                      " data rows (identification keeps every row in memory); not read — " + limits.raise());
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open file (does it exist and is it readable?)");
  DatasetReader r(path, limits);
  std::string line;
  while (std::getline(in, line)) r.line(std::move(line));
  if (in.bad()) throw ConfigError(path + ": read error");
  return r.finish();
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
