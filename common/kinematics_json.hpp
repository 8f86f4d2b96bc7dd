// JSON of the kinematics results, one writer for every report: `stewart identify`,
// `stewart evaluate` and the daemon's session report.json use the same keys
// (identified_params in Eq. 11 order, residual_history, rejected_samples, the
// per-sample table, model_check, observability). kinematics/ itself stays
// Eigen + yaml-cpp only.
#pragma once

#include "kinematics/accuracy.hpp"
#include "kinematics/identification.hpp"

#include <nlohmann/json.hpp>

#include <vector>

namespace stewart::json {

nlohmann::json toJson(const Pose& p);               ///< {t_mm: [...], angles_deg: [...]}
nlohmann::json toJson(const ErrorStats& s);
nlohmann::json paramsToJson(const Vec42& z);        ///< {"B1.x": …, …} in Eq. 11 order
nlohmann::json parameterOrder();                   ///< names in Eq. 11 order (JSON objects sort keys)
nlohmann::json historyToJson(const IdentificationSummary& s);
nlohmann::json toJson(const ModelCheck& m);
/// The summary as JSON; sample indices become `rows` (dataset rows, or the schedule's
/// pose indices in the daemon) when given.
nlohmann::json toJson(const IdentificationSummary& s, const std::vector<int>* rows = nullptr,
                      const char* set = "calibration");

}  // namespace stewart::json
