#include "stereo_common.hpp"

#include "common/config_error.hpp"
#include "common/yaml_util.hpp"
#include "vision/grey_image.hpp"
#include "vision/targets/detector.hpp"

#include <cmath>
#include <fstream>
#include <memory>

namespace stewart::cli {

using namespace stewart::vision;

vision::StereoRig loadStereo(const std::string& spec) {
  try {
    const auto comma = spec.find(',');
    if (comma != std::string::npos) return readStereoRig(spec.substr(0, comma), spec.substr(comma + 1));
    return readStereoRig(spec);
  } catch (const ConfigError& e) {
    throw Exit{exit_code::kBadInput, e.what()};
  }
}

vision::TargetLayout loadLayout(const std::string& path) {
  try {
    return loadTargetLayout(path);
  } catch (const ConfigError& e) {
    throw Exit{exit_code::kBadInput, e.what()};
  }
}

void addChainOptions(CLI::App& c, std::string& bb_t_ee, std::string& chain) {
  c.add_option("--bb-t-ee", bb_t_ee, "bb_T_ee YAML from `stewart survey` (needed by --chain ee)");
  chain = "ee";
  c.add_option("--chain", chain, "ee: bb_T_aa = bb_T_ee · ee_T_aa (Eq. 16); direct: {bb} seen with {aa}")
      ->check(CLI::IsMember({"ee", "direct"}))
      ->capture_default_str();
}

vision::StereoPoseModel loadPoseModel(const std::string& stereo, const std::string& layout, const std::string& chain,
                                      const std::string& bb_t_ee) {
  StereoPoseOptions o;
  o.bb_T_ee_frames = 0;
  if (chain == "ee") {
    if (bb_t_ee.empty()) throw Exit{exit_code::kBadInput, "--chain ee needs --bb-t-ee FILE (from `stewart survey`), or use --chain direct"};
    o.bb_T_ee_path = bb_t_ee;
  }
  const StereoRig rig = loadStereo(stereo);
  const TargetLayout l = loadLayout(layout);
  try {
    return makeStereoPoseModel(rig, l, o);
  } catch (const ConfigError& e) {
    throw Exit{exit_code::kBadInput, e.what()};
  }
}

void addStereoOptions(CLI::App& c, std::string& stereo, double& sigma_px) {
  stereo = configDir() + "/cameras/reference_stereo.yaml";
  c.add_option("--stereo", stereo,
               "Stereo calibration (ours, or OpenCV stereo_calib's INTRINSICS.yml,EXTRINSICS.yml)")
      ->capture_default_str();
  sigma_px = 0.02;
  c.add_option("--sigma-px", sigma_px, "Centre sigma (px) for detections without a covariance")->capture_default_str();
}

vision::Detections readDetectionsJson(const std::string& path, double sigma_px, const CameraIntrinsics* camera,
                                      const char* which) {
  std::ifstream in(path);
  if (!in) throw Exit{exit_code::kBadInput, path + ": cannot read the detections file"};
  nlohmann::json j;
  try {
    in >> j;
  } catch (const nlohmann::json::exception& e) {
    throw Exit{exit_code::kBadInput, path + ": not valid JSON (" + e.what() + ")"};
  }
  if (j.is_array() && !j.empty() && j[0].is_object() && (j[0].contains("targets") || j[0].contains("detections")))
    j = j[0];
  if (camera && j.is_object() && j.contains("width") && j.contains("height") && j["width"].is_number_integer() &&
      j["height"].is_number_integer()) {
    const std::string why = checkImageSize(*camera, j["width"].get<int>(), j["height"].get<int>(), which);
    if (!why.empty()) throw Exit{exit_code::kBadInput, path + ": " + why};
  }
  if (j.is_object()) j = j.contains("targets") ? j["targets"] : j.contains("detections") ? j["detections"] : j;
  if (!j.is_array())
    throw Exit{exit_code::kBadInput, path + ": expected a list of {id, x, y} (or an object with \"targets\"), as `stewart targets "
                         "detect --json` prints"};
  Detections d;
  for (std::size_t i = 0; i < j.size(); ++i) {
    const auto& t = j[i];
    const std::string where = path + ": entry " + std::to_string(i) + ": ";
    if (!t.is_object() || !t.contains("id") || !t.contains("x") || !t.contains("y") || !t["id"].is_number_integer() ||
        !t["x"].is_number() || !t["y"].is_number())
      throw Exit{exit_code::kBadInput, where + "needs integer \"id\" and numbers \"x\", \"y\" (px)"};
    TargetDetection td;
    td.id = t["id"].get<int>();
    td.centre = Eigen::Vector2d(t["x"].get<double>(), t["y"].get<double>());
    if (!td.centre.allFinite()) throw Exit{exit_code::kBadInput, where + "x, y must be finite"};
    td.quality = t.value("quality", 1.0);
    td.covariance = Eigen::Matrix2d::Identity() * sigma_px * sigma_px;
    auto readCov = [&](const nlohmann::json& c, const std::string& key, Eigen::Matrix2d& out) {
      if (!c.is_array() || c.size() != 3 || !c[0].is_number() || !c[1].is_number() || !c[2].is_number())
        throw Exit{exit_code::kBadInput, where + "\"" + key + "\" must be [xx, xy, yy] (px²)"};
      out << c[0].get<double>(), c[1].get<double>(), c[1].get<double>(), c[2].get<double>();
      if (!(out.determinant() > 0)) throw Exit{exit_code::kBadInput, where + "\"" + key + "\" is not positive definite"};
    };
    if (t.contains("cov")) readCov(t["cov"], "cov", td.covariance);
    if (t.contains("ellipse")) {  // the dot's ellipse before perspective correction (stewart targets detect --json)
      const auto& e = t["ellipse"];
      if (!e.is_object() || !e.contains("x") || !e.contains("y") || !e["x"].is_number() || !e["y"].is_number())
        throw Exit{exit_code::kBadInput, where + "\"ellipse\" needs numbers \"x\", \"y\" (px)"};
      td.has_ellipse = true;
      td.ellipse_centre = Eigen::Vector2d(e["x"].get<double>(), e["y"].get<double>());
      if (!td.ellipse_centre.allFinite()) throw Exit{exit_code::kBadInput, where + "ellipse x, y must be finite"};
      td.ellipse_covariance = td.covariance;
      if (e.contains("cov")) readCov(e["cov"], "ellipse.cov", td.ellipse_covariance);
    }
    d.push_back(td);
  }
  return d;
}

std::vector<std::pair<Detections, Detections>> readPairs(const std::vector<std::string>& files, double sigma_px,
                                                         const StereoRig* rig, const TargetLayout* layout) {
  if (files.empty() || files.size() % 2)
    throw Exit{exit_code::kBadInput, "expected pairs of files LEFT RIGHT [LEFT RIGHT …], got " + std::to_string(files.size())};
  std::unique_ptr<vision::targets::RingTargetDetector> detector;  // made at the first image
  auto fromImage = [&](const std::string& path, const CameraIntrinsics* camera, const char* which) {
    if (layout && layout->family == vision::TargetFamily::AprilTag36h11)
      throw Exit{exit_code::kBadInput, path + ": images are read with the ring-target detector; for AprilTags run `stewart targets "
                           "detect --family apriltag36h11 --json IMAGE > FILE.json` and pass the JSON files"};
    const vision::GreyResult g = vision::readGrey8(path);
    if (!g.ok) throw Exit{exit_code::kBadInput, g.reason};
    if (camera) {
      const std::string why = checkImageSize(*camera, g.grey.cols, g.grey.rows, which);
      if (!why.empty()) throw Exit{exit_code::kBadInput, path + ": " + why};
    }
    if (!detector) {
      StereoPoseOptions any_polarity;
      any_polarity.polarity = vision::targets::Polarity::Auto;
      const vision::targets::DetectorOptions o =
          layout ? detectorOptionsFor(*layout, any_polarity) : vision::targets::DetectorOptions{};
      if (!vision::targets::isSupportedBits(o.bits))
        throw Exit{exit_code::kBadInput, path + ": the layout's bits (" + std::to_string(o.bits) + ") are not a supported ring code"};
      detector = std::make_unique<vision::targets::RingTargetDetector>(o);
    }
    return Detections(detector->detect(g.grey));
  };
  std::vector<std::pair<Detections, Detections>> pairs;
  for (std::size_t i = 0; i < files.size(); i += 2) {
    Detections side[2];
    for (std::size_t k = 0; k < 2; ++k) {
      const std::string& f = files[i + k];
      const CameraIntrinsics* camera = rig ? (k == 0 ? &rig->left : &rig->right) : nullptr;
      const char* which = k == 0 ? "left" : "right";
      const bool json = f.size() >= 5 && f.compare(f.size() - 5, 5, ".json") == 0;
      side[k] = json ? readDetectionsJson(f, sigma_px, camera, which) : fromImage(f, camera, which);
    }
    pairs.emplace_back(std::move(side[0]), std::move(side[1]));
  }
  return pairs;
}

std::vector<std::vector<TriangulatedPoint>> triangulatePairs(
    const StereoRig& rig, const std::vector<std::pair<Detections, Detections>>& pairs, const TriangulationOptions& o,
    const TargetLayout* layout) {
  std::vector<std::vector<TriangulatedPoint>> frames(pairs.size());
  EccentricityWork work;
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    if (layout)
      triangulateTargets(rig, *layout, pairs[i].first, pairs[i].second, o, work, frames[i]);
    else
      triangulate(rig, pairs[i].first, pairs[i].second, o, frames[i]);
  }
  return frames;
}

nlohmann::json toJson(const TriangulatedPoint& p) {
  nlohmann::json j{{"id", p.id}, {"status", toString(p.status)}, {"ok", p.ok()}};
  if (p.status != PointStatus::RightOnly) j["left_px"] = {p.left_px.x(), p.left_px.y()};
  if (p.status != PointStatus::LeftOnly) j["right_px"] = {p.right_px.x(), p.right_px.y()};
  if (p.ok() || p.status == PointStatus::ResidualTooLarge) {
    j["X_mm"] = {p.X.x(), p.X.y(), p.X.z()};
    j["std_mm"] = {std::sqrt(p.covariance(0, 0)), std::sqrt(p.covariance(1, 1)), std::sqrt(p.covariance(2, 2))};
    j["residual_px"] = {p.residual_left.norm(), p.residual_right.norm()};
  }
  return j;
}

nlohmann::json toJson(const Eigen::Isometry3d& T) {
  nlohmann::json m = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) m.push_back({T.matrix()(r, 0), T.matrix()(r, 1), T.matrix()(r, 2), T.matrix()(r, 3)});
  return m;
}

}  // namespace stewart::cli
