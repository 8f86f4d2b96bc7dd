// The session directory of a calibration ([D2]): every file written
// atomically; the identified geometry only when the result was accepted, so a
// failed run leaves the previous geometry intact.
//   geometry.yaml   identified geometry (loadable by the daemon and by `stewart`)
//   report.json     CalibrationResult::reportJson
//   report.txt      IdentificationSummary::FullReport + Table 3 + Table 4
//   samples.csv     every captured sample (a dataset `stewart identify` reads)
#pragma once

#include "daemon/calibration/calibration_job.hpp"

#include <string>
#include <vector>

namespace stewart::daemon {

struct SessionFiles {
  std::string geometry, report_json, report_txt, samples_csv;  ///< paths written ("" when not)
};

/// Writes the files into `dir` (created when missing). Returns "" or the
/// first error; files written before the error stay (each one is whole).
std::string writeSessionFiles(const std::string& dir, const std::string& calibration_id, const Geometry& nominal,
                              const CalibrationResult& result, const std::vector<CapturedSample>& samples,
                              SessionFiles* written = nullptr, const std::string& extra_json = "{}");

/// mkdir -p; "" or the error.
std::string makeDirectories(const std::string& dir);

}  // namespace stewart::daemon
