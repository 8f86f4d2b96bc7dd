// Measurement datasets for `stewart identify`: CSV, one sample per row.
//
//   # comments and blank lines are ignored
//   q1_mm,q2_mm,q3_mm,q4_mm,q5_mm,q6_mm,x_mm,y_mm,z_mm,alpha_deg,beta_deg,gamma_deg[,set][,sigma_pos_mm,sigma_ang_deg]
//
// Angles may be given as alpha_rad, beta_rad, gamma_rad instead. Column order
// is free; the header names them; other columns (the daemon's index, utime,
// frames_used, …) are ignored. `set` is "calibration" (default) or
// "validation". A per-sample diagonal covariance comes from either
// sigma_pos_mm,sigma_ang_deg (one σ for the three positions / angles) or the
// daemon's per-axis columns sigma_x_mm,sigma_y_mm,sigma_z_mm,sigma_alpha_deg,
// sigma_beta_deg,sigma_gamma_deg (samples.csv). Numbers are decimal only
// ("0x10" or "inf" is refused, not read as 16).
//
// Size limit: identification holds every sample and its rows of the stacked
// error model (Eq. 13) in memory, about 3.6 KiB per row without σ and 5.9 KiB
// with σ (measured: README.md, "Limits on big inputs"), so a dataset file is
// read row by row and refused as soon as it has more data rows than
// DatasetLimits::max_rows (default 100 000: 0.36 / 0.59 GB; `stewart identify
// --max-rows N` raises it), or, before anything is read, when the file is
// larger than max_rows KiB + 64 KiB.
#pragma once

#include "kinematics/identification.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace stewart {

struct Dataset {
  std::vector<Sample> calibration;
  std::vector<Sample> validation;
  /// 0-based data-row index (header, comments and blank lines not counted) of
  /// each sample, parallel to calibration / validation: the indices reports use.
  std::vector<int> calibration_rows, validation_rows;
};

/// How large a dataset may be (see the header comment).
struct DatasetLimits {
  static constexpr std::size_t kDefaultMaxRows = 100000;
  static constexpr std::size_t kBytesPerRow = 1024;  ///< file-size allowance per row
  std::size_t max_rows = kDefaultMaxRows;
  /// The option that raises the limit, named in the refusal (e.g. "--max-rows"); empty when the
  /// caller has none (the refusal then says to split the dataset).
  std::string option;
  std::string raise() const {
    return option.empty() ? "split the dataset" : "raise the limit with " + option + " N";
  }
  std::uint64_t maxBytes() const { return static_cast<std::uint64_t>(max_rows) * kBytesPerRow + 65536; }
};

/// Parses a dataset; throws ConfigError("file:line: column: what") on any
/// malformed row (no partial results), and when the file is beyond `limits`
/// (checked on the file size before reading, then on the row count while reading).
Dataset loadDataset(const std::string& path, const DatasetLimits& limits = {});
Dataset parseDataset(const std::string& text, const std::string& name, const DatasetLimits& limits = {});

/// CSV text of samples (angles in degrees) in the format above.
std::string datasetToCsv(const Dataset& d);

}  // namespace stewart
