// Shared pieces of the stereo / metrology subcommands ([V2]): loading the
// rig, layout and the pose model (bb_T_ee) with CLI errors, reading target detections from the
// JSON that `stewart targets detect --json` prints, and JSON output.
#pragma once

#include "common.hpp"

#include "vision/stereo/stereo_pose.hpp"

#include <string>
#include <utility>
#include <vector>

namespace stewart::cli {

/// Stereo file (ours, or OpenCV stereo_calib's "intrinsics.yml,extrinsics.yml").
vision::StereoRig loadStereo(const std::string& spec);
vision::TargetLayout loadLayout(const std::string& path);

/// Adds --bb-t-ee FILE and --chain ee|direct (the pose commands: measure, repeatability).
void addChainOptions(CLI::App& c, std::string& bb_t_ee, std::string& chain);
/// vision's "stereo pair → pose" model of those commands: --stereo, --layout and, with --chain ee,
/// the bb_T_ee file (Exit 2 without it or when malformed); bb_T_ee is never measured online here.
vision::StereoPoseModel loadPoseModel(const std::string& stereo, const std::string& layout, const std::string& chain,
                                      const std::string& bb_t_ee);

/// Detections of one image from JSON: a list of {id, x, y[, quality][, cov: [xx, xy, yy]]},
/// or an object holding such a list under "targets" or "detections" (the first
/// element of a list of such objects, as `stewart targets detect --json` prints
/// one per image). Without "cov" the covariance is sigma_px²·I. When the JSON
/// names the image size ("width", "height") and `camera` has one, they must agree.
vision::Detections readDetectionsJson(const std::string& path, double sigma_px,
                                      const vision::CameraIntrinsics* camera = nullptr, const char* which = "");

/// LEFT RIGHT LEFT RIGHT … → pairs. Each file is a detections JSON (*.json) or an
/// image, which the [V1] ring-target detector reads (N and scheme of `layout`, or 14
/// and schneider without one; polarity auto; dots ≥ 9 px); images must have the
/// calibration's size.
std::vector<std::pair<vision::Detections, vision::Detections>> readPairs(const std::vector<std::string>& files,
                                                                         double sigma_px,
                                                                         const vision::StereoRig* rig = nullptr,
                                                                         const vision::TargetLayout* layout = nullptr);

/// Triangulates every pair (frames of triangulated points); with a layout, the
/// eccentricity of circular targets is corrected from their clusters' planes
/// (vision::triangulateTargets).
std::vector<std::vector<vision::TriangulatedPoint>> triangulatePairs(
    const vision::StereoRig& rig, const std::vector<std::pair<vision::Detections, vision::Detections>>& pairs,
    const vision::TriangulationOptions& o, const vision::TargetLayout* layout = nullptr);

nlohmann::json toJson(const vision::TriangulatedPoint& p);
nlohmann::json toJson(const Eigen::Isometry3d& T);

/// Adds --stereo FILE (default config/cameras/reference_stereo.yaml) and --sigma-px.
void addStereoOptions(CLI::App& c, std::string& stereo, double& sigma_px);

void registerStereoCalibrate(CLI::App& app);
void registerStereoMeasure(CLI::App& app);    ///< measure, survey
void registerMetrology(CLI::App& app);        ///< scale-bar-check, single-point, repeatability

}  // namespace stewart::cli
