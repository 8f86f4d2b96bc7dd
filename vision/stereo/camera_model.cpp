#include "vision/stereo/camera_model.hpp"

#include "common/atomic_file.hpp"
#include "common/config_error.hpp"
#include "common/yaml_util.hpp"

#include <Eigen/LU>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>

#include <cmath>
#include <map>
#include <set>
#include <sstream>

namespace stewart::vision {

Eigen::Matrix3d CameraIntrinsics::K() const {
  Eigen::Matrix3d k;
  k << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  return k;
}

Vec2 distortNormalised(const CameraIntrinsics& c, const Vec2& xy, Mat2* J) {
  const auto& d = c.D;
  const double x = xy.x(), y = xy.y();
  const double r2 = x * x + y * y, r4 = r2 * r2, r6 = r4 * r2;
  const double num = 1 + d[0] * r2 + d[1] * r4 + d[4] * r6;
  const double den = 1 + d[5] * r2 + d[6] * r4 + d[7] * r6;
  const double s = num / den;
  Vec2 out(x * s + 2 * d[2] * x * y + d[3] * (r2 + 2 * x * x),
           y * s + d[2] * (r2 + 2 * y * y) + 2 * d[3] * x * y);
  if (J) {
    // ds/d(r²), then the chain through r² = x² + y².
    const double dnum = d[0] + 2 * d[1] * r2 + 3 * d[4] * r4;
    const double dden = d[5] + 2 * d[6] * r2 + 3 * d[7] * r4;
    const double ds = (dnum * den - num * dden) / (den * den);
    (*J)(0, 0) = s + x * ds * 2 * x + 2 * d[2] * y + d[3] * 6 * x;
    (*J)(0, 1) = x * ds * 2 * y + 2 * d[2] * x + d[3] * 2 * y;
    (*J)(1, 0) = y * ds * 2 * x + d[2] * 2 * x + 2 * d[3] * y;
    (*J)(1, 1) = s + y * ds * 2 * y + d[2] * 6 * y + 2 * d[3] * x;
  }
  return out;
}

Vec2 normalisedToPixel(const CameraIntrinsics& c, const Vec2& xy, Mat2* J) {
  Mat2 Jd;
  const Vec2 xd = distortNormalised(c, xy, J ? &Jd : nullptr);
  if (J) {
    J->row(0) = c.fx * Jd.row(0);
    J->row(1) = c.fy * Jd.row(1);
  }
  return Vec2(c.fx * xd.x() + c.cx, c.fy * xd.y() + c.cy);
}

bool pixelToNormalised(const CameraIntrinsics& c, const Vec2& px, Vec2& xy) {
  const Vec2 target((px.x() - c.cx) / c.fx, (px.y() - c.cy) / c.fy);
  xy = target;
  Mat2 J;
  for (int it = 0; it < 20; ++it) {
    const Vec2 r = distortNormalised(c, xy, &J) - target;
    if (!r.allFinite()) return false;
    const double det = J.determinant();
    if (std::abs(det) < 1e-12) return false;
    const Vec2 step = J.inverse() * r;
    xy -= step;
    if (step.squaredNorm() < 1e-26) return xy.allFinite();
  }
  return (distortNormalised(c, xy) - target).norm() < 1e-10;
}

Vec2 projectPoint(const CameraIntrinsics& c, const Eigen::Vector3d& X, Eigen::Matrix<double, 2, 3>* J) {
  const double iz = 1.0 / X.z();
  const Vec2 xy(X.x() * iz, X.y() * iz);
  Mat2 Jp;
  const Vec2 px = normalisedToPixel(c, xy, J ? &Jp : nullptr);
  if (J) {
    Eigen::Matrix<double, 2, 3> Jn;
    Jn << iz, 0, -X.x() * iz * iz, 0, iz, -X.y() * iz * iz;
    *J = Jp * Jn;
  }
  return px;
}

std::string checkImageSize(const CameraIntrinsics& c, int width, int height, const char* which) {
  if (c.width <= 0 || c.height <= 0 || (c.width == width && c.height == height)) return {};
  return std::string(which) + " image is " + std::to_string(width) + "x" + std::to_string(height) +
         " but the camera was calibrated at " + std::to_string(c.width) + "x" + std::to_string(c.height) +
         " — use the calibration of this camera mode, or recalibrate";
}

Eigen::Matrix3d StereoRig::essential() const {
  Eigen::Matrix3d tx;
  tx << 0, -T.z(), T.y(), T.z(), 0, -T.x(), -T.y(), T.x(), 0;
  return tx * R;
}

Eigen::Matrix3d StereoRig::fundamental() const {
  return right.K().inverse().transpose() * essential() * left.K().inverse();
}

namespace {

// Line (1-based) of the first "key:" in a YAML text, for error messages.
int lineOf(const std::string& text, const std::string& key) {
  std::istringstream in(text);
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    const auto p = line.find_first_not_of(' ');
    if (p != std::string::npos && line.compare(p, key.size() + 1, key + ":") == 0) return n;
  }
  return 0;
}

/// Top-level keys (column 0, "key:") given more than once, as yaml::warn messages; OpenCV's
/// parser keeps the first silently. The files are flat maps, nested values are indented.
void warnDuplicateTopKeys(const std::string& path, const std::string& text) {
  std::istringstream in(text);
  std::string line;
  std::map<std::string, int> first;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.empty() || line[0] == ' ' || line[0] == '%' || line[0] == '#' || line[0] == '-') continue;
    const auto colon = line.find(':');
    if (colon == std::string::npos || colon == 0) continue;
    const std::string key = line.substr(0, colon);
    const auto [it, fresh] = first.emplace(key, n);
    if (!fresh)
      yaml::warn(path + ":" + std::to_string(n) + ": " + key + ": given twice (also at line " +
                 std::to_string(it->second) + "); the one at line " + std::to_string(it->second) +
                 " is used (OpenCV's reader keeps the first), this one is ignored — delete one");
  }
}

struct Reader {
  std::string path, text;
  cv::FileStorage fs;
  mutable std::set<std::string> used;  ///< keys looked at, for warnUnknown()

  /// Warns (yaml::warn, file:line) about every top-level key neither read nor in `derived`
  /// (values the writer adds for other programs, e.g. E, F and the rectification).
  void warnUnknown(const std::set<std::string>& derived) const {
    for (const std::string& k : fs.root().keys())
      if (!used.count(k) && !derived.count(k))
        yaml::warn(path + ":" + std::to_string(lineOf(text, k)) + ": " + k +
                   ": unknown key, ignored — a typo, or a key of another version? (see vision/stereo/README.md)");
  }

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    const int line = lineOf(text, key);
    throw ConfigError(path + ":" + (line ? std::to_string(line) : std::string("?")) + ": " + key + ": " + what);
  }

  explicit Reader(const std::string& p) : path(p), text(yaml::readTextFile(p)) {
    try {
      fs.open(text, cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
    } catch (const cv::Exception& e) {
      throw ConfigError(path + ": not a readable OpenCV YAML file (" + e.msg +
                        ") — write it with `stewart stereo-calibrate` or OpenCV's cv::FileStorage");
    } catch (const std::exception& e) {
      // OpenCV's parser lets std::length_error out of some malformed files (found by fuzz_config_files).
      throw ConfigError(path + ": not a readable OpenCV YAML file (" + e.what() +
                        ") — write it with `stewart stereo-calibrate` or OpenCV's cv::FileStorage");
    }
    if (!fs.isOpened())
      throw ConfigError(path + ": not a readable OpenCV YAML file — it must start with %YAML:1.0");
    // A sequence or scalar at the top makes every fs[key] throw cv::Exception (found by fuzz_config_files).
    if (!fs.root().isMap())
      throw ConfigError(path + ": the top level must be a map of keys (K_left, D_left, …), not a list or a value "
                               "— write it with `stewart stereo-calibrate`");
  }
  bool has(const std::string& key) const {
    used.insert(key);
    return !fs[key].empty() && !fs[key].isNone();
  }

  cv::Mat mat(const std::string& key, int rows, int cols, bool allow_any_cols = false) const {
    if (!has(key)) fail(key, "missing — expected a " + std::to_string(rows) + "x" + std::to_string(cols) + " !!opencv-matrix");
    cv::Mat m;
    try {
      fs[key] >> m;
    } catch (const cv::Exception& e) {
      fail(key, "not an !!opencv-matrix (" + e.msg + ")");
    }
    if (m.empty()) fail(key, "not an !!opencv-matrix with rows, cols, dt and data");
    m.convertTo(m, CV_64F);
    const bool shape_ok = allow_any_cols ? (m.total() >= 4 && m.total() <= 8 && (m.rows == 1 || m.cols == 1))
                                         : (m.rows == rows && m.cols == cols);
    if (!shape_ok)
      fail(key, "has shape " + std::to_string(m.rows) + "x" + std::to_string(m.cols) + ", expected " +
                    (allow_any_cols ? std::string("1x4, 1x5 or 1x8 distortion coefficients")
                                    : std::to_string(rows) + "x" + std::to_string(cols)));
    for (auto it = m.begin<double>(); it != m.end<double>(); ++it)
      if (!std::isfinite(*it)) fail(key, "contains a non-finite value");
    return m;
  }
  int integer(const std::string& key, int fallback) const {
    if (!has(key)) return fallback;
    if (!fs[key].isInt()) fail(key, "must be an integer");
    return static_cast<int>(fs[key]);
  }
  double real(const std::string& key, double fallback) const {
    if (!has(key)) return fallback;
    if (!fs[key].isReal() && !fs[key].isInt()) fail(key, "must be a number");
    return static_cast<double>(fs[key]);
  }
};

CameraIntrinsics readCamera(const Reader& r, const std::string& kkey, const std::string& dkey,
                            const std::string& wkey, const std::string& hkey) {
  CameraIntrinsics c;
  const cv::Mat K = r.mat(kkey, 3, 3);
  c.fx = K.at<double>(0, 0);
  c.fy = K.at<double>(1, 1);
  c.cx = K.at<double>(0, 2);
  c.cy = K.at<double>(1, 2);
  if (!(c.fx > 0 && c.fy > 0)) r.fail(kkey, "focal lengths must be positive");
  const cv::Mat D = r.mat(dkey, 1, 5, true);
  for (std::size_t i = 0; i < D.total(); ++i) c.D[i] = D.at<double>(static_cast<int>(i));
  c.width = r.integer(wkey, 0);
  c.height = r.integer(hkey, 0);
  if (c.width < 0 || c.height < 0) r.fail(wkey, "image size must be positive");
  return c;
}

void writeCamera(cv::FileStorage& fs, const std::string& suffix, const CameraIntrinsics& c) {
  cv::Mat K, D(1, c.rational() ? 8 : 5, CV_64F);
  cv::eigen2cv(c.K(), K);
  for (int i = 0; i < D.cols; ++i) D.at<double>(i) = c.D[static_cast<std::size_t>(i)];
  fs << "image_width" + suffix << c.width << "image_height" + suffix << c.height;
  fs << "K" + suffix << K << "D" + suffix << D;
}

}  // namespace

StereoRig readStereoRig(const std::string& path, const std::string& extrinsics_path) {
  StereoRig rig;
  const Reader r(path);
  if (extrinsics_path.empty()) {
    if (!r.has("K_left") && r.has("M1"))
      throw ConfigError(path + ": looks like OpenCV stereo_calib's intrinsics.yml (M1, D1, M2, D2) — pass its "
                               "extrinsics.yml (R, T) too");
    rig.left = readCamera(r, "K_left", "D_left", "image_width_left", "image_height_left");
    rig.right = readCamera(r, "K_right", "D_right", "image_width_right", "image_height_right");
    cv::cv2eigen(r.mat("R", 3, 3), rig.R);
    cv::Mat T = r.mat("T", 3, 1);
    rig.T = Eigen::Vector3d(T.at<double>(0), T.at<double>(1), T.at<double>(2));
    rig.rms_px = r.real("rms_px", -1);
    rig.epipolar_px = r.real("epipolar_px", -1);
  } else {
    rig.left = readCamera(r, "M1", "D1", "image_width", "image_height");
    rig.right = readCamera(r, "M2", "D2", "image_width", "image_height");
    const Reader e(extrinsics_path);
    cv::cv2eigen(e.mat("R", 3, 3), rig.R);
    cv::Mat T = e.mat("T", 3, 1);
    rig.T = Eigen::Vector3d(T.at<double>(0), T.at<double>(1), T.at<double>(2));
  }
  const double orth = (rig.R.transpose() * rig.R - Eigen::Matrix3d::Identity()).norm();
  if (orth > 1e-6 || rig.R.determinant() < 0)
    r.fail("R", "is not a rotation matrix (RᵀR − I = " + std::to_string(orth) + ") — recalibrate the pair");
  if (rig.T.norm() <= 0) r.fail("T", "baseline is zero — recalibrate the pair");
  // Written by stereoRigToYaml / OpenCV's stereo_calib for other programs, not read here.
  const std::set<std::string> derived = {"E", "F", "R1", "R2", "P1", "P2", "Q"};
  r.warnUnknown(derived);
  warnDuplicateTopKeys(path, r.text);
  if (!extrinsics_path.empty()) {
    const Reader e(extrinsics_path);  // its keys, once more (cheap: a few matrices)
    e.has("R");
    e.has("T");
    e.warnUnknown(derived);
    warnDuplicateTopKeys(extrinsics_path, e.text);
  }
  return rig;
}

std::string stereoRigToYaml(const StereoRig& rig) {
  cv::FileStorage fs(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
  fs.writeComment(
      " stewart-calib stereo pair (vision/stereo/README.md). Units: px, mm. X_right = R*X_left + T; the\n"
      " measurement frame is the left camera's. D = (k1, k2, p1, p2, k3[, k4, k5, k6]), OpenCV's model.");
  writeCamera(fs, "_left", rig.left);
  writeCamera(fs, "_right", rig.right);
  cv::Mat R, T, E, F;
  cv::eigen2cv(rig.R, R);
  cv::eigen2cv(Eigen::Matrix<double, 3, 1>(rig.T), T);
  cv::eigen2cv(rig.essential(), E);
  cv::eigen2cv(rig.fundamental(), F);
  fs << "R" << R << "T" << T << "E" << E << "F" << F;
  if (rig.left.width > 0 && rig.left.height > 0) {
    cv::Mat Kl, Kr, Dl(1, 8, CV_64F), Dr(1, 8, CV_64F), R1, R2, P1, P2, Q;
    cv::eigen2cv(rig.left.K(), Kl);
    cv::eigen2cv(rig.right.K(), Kr);
    for (int i = 0; i < 8; ++i) {
      Dl.at<double>(i) = rig.left.D[static_cast<std::size_t>(i)];
      Dr.at<double>(i) = rig.right.D[static_cast<std::size_t>(i)];
    }
    cv::stereoRectify(Kl, Dl, Kr, Dr, cv::Size(rig.left.width, rig.left.height), R, T, R1, R2, P1, P2, Q,
                      cv::CALIB_ZERO_DISPARITY, 0);
    fs.writeComment(" Rectification (cv::stereoRectify, CALIB_ZERO_DISPARITY, alpha 0)");
    fs << "R1" << R1 << "R2" << R2 << "P1" << P1 << "P2" << P2 << "Q" << Q;
  }
  if (rig.rms_px >= 0) fs << "rms_px" << rig.rms_px;
  if (rig.epipolar_px >= 0) fs << "epipolar_px" << rig.epipolar_px;
  return fs.releaseAndGetString();
}

std::string writeStereoRig(const std::string& path, const StereoRig& rig) {
  return writeFileAtomically(path, stereoRigToYaml(rig));
}

}  // namespace stewart::vision
