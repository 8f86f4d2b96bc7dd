// Metrology procedures of the paper: single-point accuracy per ASME
// B89.4.22-2004 (§4 Step 2: 30 repeated measurements of one target, the
// accuracy is the largest deviation of a measurement from their mean; paper:
// 44.136 µm) and repeatability per §5 (15 repeated measurements of one
// commanded pose, dP and dΦ per Eq. 20; paper: 64.252 µm, 51.888″).
#pragma once

#include "kinematics/accuracy.hpp"
#include "vision/stereo/pose_measurement.hpp"

#include <string>
#include <vector>

namespace stewart::vision {

inline constexpr int kAsmeSinglePointMeasurements = 30;
inline constexpr int kRepeatabilityMeasurements = 15;

struct SinglePointAccuracy {
  int n = 0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();  ///< mm
  double max_deviation_mm = 0;                      ///< the ASME figure
  double rms_deviation_mm = 0;
  Eigen::Vector3d std_mm = Eigen::Vector3d::Zero();  ///< per axis (sample std)
  std::string warning;  ///< e.g. fewer measurements than the procedure asks for
};
SinglePointAccuracy singlePointAccuracy(const std::vector<Eigen::Vector3d>& measurements);

/// The position of one target (by ID) in each of a series of triangulated
/// frames; frames where it was not triangulated are counted in `missing`.
std::vector<Eigen::Vector3d> targetSeries(const std::vector<std::vector<TriangulatedPoint>>& frames, int id,
                                          int* missing = nullptr);

/// Repeatability (Table 2): kinematics' repeatability() over measured poses.
struct RepeatabilityReport {
  Repeatability r;
  std::vector<PoseError> deviations;  ///< per measurement from the mean (Eq. 20)
  std::string warning;
};
RepeatabilityReport repeatabilityOf(const std::vector<Pose>& poses);

/// Fixed-width text like the paper's Table 2: one row per measurement (pose and
/// its dP, dΦ from the mean), then the mean and the maxima.
std::string formatTable2(const std::vector<Pose>& poses, const RepeatabilityReport& rep);
/// Text report of the single-point procedure (one row per measurement).
std::string formatSinglePoint(const std::vector<Eigen::Vector3d>& m, const SinglePointAccuracy& a, int id);

/// Scale bar (§4 Step 1): the distance between two targets of a bar of known
/// length over many stereo pairs.
struct ScaleBarCheck {
  int n = 0, missing = 0;
  double nominal_mm = 0, mean_mm = 0, std_mm = 0;
  double mean_error_mm = 0, max_abs_error_mm = 0;  ///< against the nominal length
};
ScaleBarCheck scaleBarCheck(const std::vector<std::vector<TriangulatedPoint>>& frames, int id_a, int id_b,
                            double length_mm);

}  // namespace stewart::vision
