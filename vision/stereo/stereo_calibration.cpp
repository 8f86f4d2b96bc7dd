#include "vision/stereo/stereo_calibration.hpp"

#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace stewart::vision {

cv::Ptr<cv::aruco::CharucoBoard> charucoBoard(const BoardSpec& board);

int BoardSpec::cornerCols() const { return kind == Kind::Charuco ? cols - 1 : cols; }
int BoardSpec::cornerRows() const { return kind == Kind::Charuco ? rows - 1 : rows; }

std::vector<cv::Point3f> BoardSpec::objectPoints() const {
  std::vector<cv::Point3f> p;
  if (kind == Kind::Charuco) return charucoBoard(*this)->chessboardCorners;  // index = ChArUco corner ID
  p.reserve(static_cast<std::size_t>(rows * cols));
  const float s = static_cast<float>(square_mm);
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j) {
      if (kind == Kind::AsymmetricCircles)
        p.emplace_back(static_cast<float>(2 * j + i % 2) * s, static_cast<float>(i) * s, 0.f);
      else
        p.emplace_back(static_cast<float>(j) * s, static_cast<float>(i) * s, 0.f);
    }
  return p;
}

BoardParse parseBoardSpec(const std::string& text) {
  BoardParse r;
  const auto c1 = text.find(':');
  const auto c2 = c1 == std::string::npos ? c1 : text.find(':', c1 + 1);
  const std::string usage =
      " — expected chessboard:COLSxROWS:SQUARE_MM (inner corners), charuco:SQUARESXxSQUARESY:SQUARE_MM:MARKER_MM[:DICT], "
      "circles:COLSxROWS:PITCH_MM or acircles:COLSxROWS:PITCH_MM, e.g. chessboard:9x6:25";
  if (c2 == std::string::npos) {
    r.reason = "board '" + text + "'" + usage;
    return r;
  }
  const std::string kind = text.substr(0, c1), dims = text.substr(c1 + 1, c2 - c1 - 1);
  std::string size = text.substr(c2 + 1);
  if (kind == "charuco") {
    // charuco:SQUARESXxSQUARESY:SQUARE_MM:MARKER_MM[:DICT]
    r.board.kind = BoardSpec::Kind::Charuco;
    const auto c3 = size.find(':');
    if (c3 == std::string::npos) {
      r.reason = "board '" + text + "': ChArUco needs charuco:SQUARESXxSQUARESY:SQUARE_MM:MARKER_MM[:DICT], e.g. "
                 "charuco:11x8:30:22:DICT_5X5_100";
      return r;
    }
    std::string rest = size.substr(c3 + 1);
    size = size.substr(0, c3);
    const auto c4 = rest.find(':');
    if (c4 != std::string::npos) {
      r.board.dictionary = rest.substr(c4 + 1);
      rest = rest.substr(0, c4);
    }
    char* e = nullptr;
    r.board.marker_mm = std::strtod(rest.c_str(), &e);
    if (e == rest.c_str() || *e != '\0' || !(r.board.marker_mm > 0)) {
      r.reason = "board '" + text + "': marker size '" + rest + "' must be a positive number of mm";
      return r;
    }
    if (arucoDictionary(r.board.dictionary) < 0) {
      r.reason = "board '" + text + "': unknown ArUco dictionary '" + r.board.dictionary +
                 "' — use DICT_4X4_50 … DICT_7X7_1000 or DICT_ARUCO_ORIGINAL";
      return r;
    }
  } else if (kind == "chessboard")
    r.board.kind = BoardSpec::Kind::Chessboard;
  else if (kind == "circles")
    r.board.kind = BoardSpec::Kind::Circles;
  else if (kind == "acircles")
    r.board.kind = BoardSpec::Kind::AsymmetricCircles;
  else {
    r.reason = "board kind '" + kind + "' is not supported" + usage;
    return r;
  }
  char x = 0, extra = 0;
  if (std::sscanf(dims.c_str(), "%d%c%d%c", &r.board.cols, &x, &r.board.rows, &extra) != 3 || (x != 'x' && x != 'X') ||
      r.board.cols < 2 || r.board.rows < 2) {
    r.reason = "board size '" + dims + "' must be COLSxROWS with both ≥ 2" + usage;
    return r;
  }
  char* end = nullptr;
  r.board.square_mm = std::strtod(size.c_str(), &end);
  if (end == size.c_str() || *end != '\0' || !(r.board.square_mm > 0) || !std::isfinite(r.board.square_mm)) {
    r.reason = "board square size '" + size + "' must be a positive number of mm" + usage;
    return r;
  }
  if (r.board.kind == BoardSpec::Kind::Charuco && !(r.board.marker_mm < r.board.square_mm)) {
    r.reason = "board '" + text + "': the marker must be smaller than the square";
    return r;
  }
  if (r.board.kind == BoardSpec::Kind::Charuco && (r.board.cols < 3 || r.board.rows < 3)) {
    r.reason = "board '" + text + "': a ChArUco board needs at least 3x3 squares";
    return r;
  }
  r.ok = true;
  return r;
}

double smallestSquarePx(const std::vector<cv::Point2f>& c, const std::vector<int>& ids, const BoardSpec& board) {
  const int w = board.cornerCols();
  double s = 1e30;
  for (std::size_t a = 0; a < ids.size(); ++a)
    for (std::size_t b = 0; b < ids.size(); ++b) {
      const int da = ids[b] - ids[a];
      const bool right = da == 1 && ids[a] % w != w - 1, below = da == w;
      if (right || below) s = std::min(s, static_cast<double>(cv::norm(c[a] - c[b])));
    }
  return s;
}

int autoRefineHalfWindow(const std::vector<cv::Point2f>& c, const std::vector<int>& ids, const BoardSpec& board) {
  const double s = smallestSquarePx(c, ids, board);
  return std::max(1, static_cast<int>(std::floor(kMaxWindowFraction * s)));
}

int arucoDictionary(const std::string& name) {
  static const std::pair<const char*, int> k[] = {
      {"DICT_4X4_50", cv::aruco::DICT_4X4_50},     {"DICT_4X4_100", cv::aruco::DICT_4X4_100},
      {"DICT_4X4_250", cv::aruco::DICT_4X4_250},   {"DICT_4X4_1000", cv::aruco::DICT_4X4_1000},
      {"DICT_5X5_50", cv::aruco::DICT_5X5_50},     {"DICT_5X5_100", cv::aruco::DICT_5X5_100},
      {"DICT_5X5_250", cv::aruco::DICT_5X5_250},   {"DICT_5X5_1000", cv::aruco::DICT_5X5_1000},
      {"DICT_6X6_50", cv::aruco::DICT_6X6_50},     {"DICT_6X6_100", cv::aruco::DICT_6X6_100},
      {"DICT_6X6_250", cv::aruco::DICT_6X6_250},   {"DICT_6X6_1000", cv::aruco::DICT_6X6_1000},
      {"DICT_7X7_50", cv::aruco::DICT_7X7_50},     {"DICT_7X7_100", cv::aruco::DICT_7X7_100},
      {"DICT_7X7_250", cv::aruco::DICT_7X7_250},   {"DICT_7X7_1000", cv::aruco::DICT_7X7_1000},
      {"DICT_ARUCO_ORIGINAL", cv::aruco::DICT_ARUCO_ORIGINAL}};
  const std::string n = name.rfind("DICT_", 0) == 0 ? name : "DICT_" + name;
  for (const auto& [key, value] : k)
    if (n == key) return value;
  return -1;
}

cv::Ptr<cv::aruco::CharucoBoard> charucoBoard(const BoardSpec& board) {
  return cv::aruco::CharucoBoard::create(board.cols, board.rows, static_cast<float>(board.square_mm),
                                         static_cast<float>(board.marker_mm),
                                         cv::aruco::getPredefinedDictionary(arucoDictionary(board.dictionary)));
}

BoardDetection detectBoard(const cv::Mat& grey, const BoardSpec& board, const CornerOptions& o) {
  BoardDetection d;
  const cv::Size pattern(board.cols, board.rows);
  if (grey.empty() || grey.type() != CV_8UC1) {
    d.reason = "image is empty or not 8-bit grey";
    return d;
  }
  auto refine = [&] {
    // The window must stay inside the four squares around the corner.
    const int w = std::min(o.refine_half_window, autoRefineHalfWindow(d.corners, d.ids, board));
    if (w > 0)
      cv::cornerSubPix(grey, d.corners, cv::Size(w, w), cv::Size(-1, -1),
                       cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-4));
  };
  auto allIds = [&] {
    d.ids.resize(d.corners.size());
    for (std::size_t i = 0; i < d.ids.size(); ++i) d.ids[i] = static_cast<int>(i);
  };
  if (board.kind == BoardSpec::Kind::Chessboard) {
    // Fast rejection: without chessboard-like corners anywhere, the full search below takes seconds per
    // image (minutes per calibration on a noise pair) only to fail ([R1] defect 6); cv::checkChessboard
    // (what CALIB_CB_FAST_CHECK runs) answers in milliseconds.
    if (!cv::checkChessboard(grey, pattern)) {
      d.reason = "chessboard with " + std::to_string(board.cols) + "x" + std::to_string(board.rows) +
                 " inner corners not found: no chessboard corners anywhere in the image (fast check)";
      return d;
    }
    d.full_search = true;
    bool found = false;
    if (o.sector_based)
      found = cv::findChessboardCornersSB(grey, pattern, d.corners, cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_ACCURACY);
    if (!found)
      found = cv::findChessboardCorners(grey, pattern, d.corners,
                                        cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
    if (!found) {
      d.corners.clear();
      d.reason = "chessboard with " + std::to_string(board.cols) + "x" + std::to_string(board.rows) +
                 " inner corners not found";
      return d;
    }
    allIds();
    refine();
  } else if (board.kind == BoardSpec::Kind::Charuco) {
    const cv::Ptr<cv::aruco::CharucoBoard> cb = charucoBoard(board);
    std::vector<std::vector<cv::Point2f>> marker_corners;
    std::vector<int> marker_ids;
    cv::aruco::detectMarkers(grey, cb->dictionary, marker_corners, marker_ids);
    if (marker_ids.size() < 2) {
      d.reason = "ChArUco board: " + std::to_string(marker_ids.size()) + " markers of " + board.dictionary + " found";
      return d;
    }
    cv::aruco::interpolateCornersCharuco(marker_corners, marker_ids, grey, cb, d.corners, d.ids);
    if (d.corners.size() < kMinCornersPerView) {
      d.reason = "ChArUco board: only " + std::to_string(d.corners.size()) + " corners found (need " +
                 std::to_string(kMinCornersPerView) + ")";
      d.corners.clear();
      d.ids.clear();
      return d;
    }
    refine();
  } else {
    const int flags = board.kind == BoardSpec::Kind::Circles ? cv::CALIB_CB_SYMMETRIC_GRID : cv::CALIB_CB_ASYMMETRIC_GRID;
    if (!cv::findCirclesGrid(grey, pattern, d.corners, flags)) {
      d.corners.clear();
      d.reason = "circle grid " + std::to_string(board.cols) + "x" + std::to_string(board.rows) + " not found";
      return d;
    }
    allIds();
  }
  d.found = true;
  return d;
}

namespace {

using Points2 = std::vector<std::vector<cv::Point2f>>;
using Points3 = std::vector<std::vector<cv::Point3f>>;

int modelFlags(const StereoCalibrationOptions& o) {
  int f = 0;
  if (o.rational_model) f |= cv::CALIB_RATIONAL_MODEL;
  if (o.fix_k3) f |= cv::CALIB_FIX_K3;
  if (o.zero_tangent) f |= cv::CALIB_ZERO_TANGENT_DIST;
  if (o.fix_aspect_ratio) f |= cv::CALIB_FIX_ASPECT_RATIO;
  if (o.fix_principal_point) f |= cv::CALIB_FIX_PRINCIPAL_POINT;
  return f;
}

struct Mono {
  cv::Mat K, D;
  double rms = 0;
  std::vector<double> per_view;
};

Mono calibrateMono(const Points3& obj, const Points2& img, cv::Size size, int flags) {
  Mono m;
  m.K = cv::Mat::eye(3, 3, CV_64F);
  std::vector<cv::Mat> rv, tv;
  cv::Mat sd_i, sd_e, pve;
  m.rms = cv::calibrateCamera(obj, img, size, m.K, m.D, rv, tv, sd_i, sd_e, pve, flags,
                              cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-12));
  for (int i = 0; i < pve.rows; ++i) m.per_view.push_back(pve.at<double>(i));
  return m;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

CameraIntrinsics toIntrinsics(const cv::Mat& K, const cv::Mat& D, cv::Size size) {
  CameraIntrinsics c;
  c.fx = K.at<double>(0, 0);
  c.fy = K.at<double>(1, 1);
  c.cx = K.at<double>(0, 2);
  c.cy = K.at<double>(1, 2);
  for (std::size_t i = 0; i < std::min<std::size_t>(8, D.total()); ++i) c.D[i] = D.at<double>(static_cast<int>(i));
  c.width = size.width;
  c.height = size.height;
  return c;
}

cv::Mat distortionMat(const CameraIntrinsics& c) {
  cv::Mat D(1, 8, CV_64F);
  for (int i = 0; i < 8; ++i) D.at<double>(i) = c.D[static_cast<std::size_t>(i)];
  return D;
}

double coverage(const Points2& pts, cv::Size size) {
  constexpr int gx = 16, gy = 12;
  std::vector<char> cell(gx * gy, 0);
  for (const auto& v : pts)
    for (const auto& p : v) {
      const int i = std::clamp(static_cast<int>(p.x / static_cast<float>(size.width) * gx), 0, gx - 1);
      const int j = std::clamp(static_cast<int>(p.y / static_cast<float>(size.height) * gy), 0, gy - 1);
      cell[static_cast<std::size_t>(j * gx + i)] = 1;
    }
  return static_cast<double>(std::count(cell.begin(), cell.end(), 1)) / (gx * gy);
}

}  // namespace

std::pair<double, double> epipolarError(const StereoRig& rig, const Points2& left, const Points2& right) {
  cv::Mat Kl, Kr, F;
  cv::eigen2cv(rig.left.K(), Kl);
  cv::eigen2cv(rig.right.K(), Kr);
  cv::eigen2cv(rig.fundamental(), F);
  double sum = 0;
  std::size_t n = 0;
  for (std::size_t v = 0; v < left.size(); ++v) {
    std::vector<cv::Point2f> ul, ur;
    cv::undistortPoints(left[v], ul, Kl, distortionMat(rig.left), cv::noArray(), Kl);
    cv::undistortPoints(right[v], ur, Kr, distortionMat(rig.right), cv::noArray(), Kr);
    std::vector<cv::Vec3f> ll, lr;  // lines in the other image
    cv::computeCorrespondEpilines(ul, 1, F, lr);
    cv::computeCorrespondEpilines(ur, 2, F, ll);
    for (std::size_t i = 0; i < ul.size(); ++i) {
      sum += std::abs(ur[i].x * lr[i][0] + ur[i].y * lr[i][1] + lr[i][2]) +
             std::abs(ul[i].x * ll[i][0] + ul[i].y * ll[i][1] + ll[i][2]);
      ++n;
    }
  }
  if (n == 0) return {0, 0};
  return {sum / (2.0 * static_cast<double>(n)), sum / static_cast<double>(n)};
}

StereoCalibrationResult calibrateStereo(const std::vector<StereoView>& views, const BoardSpec& board,
                                        const StereoCalibrationOptions& o) {
  StereoCalibrationResult r;
  cv::Size size_l, size_r;
  Points2 pl, pr;
  Points3 po;                      // object points of each used pair (the corners seen in both images)
  std::vector<std::size_t> index;  // view index of each used pair
  const std::vector<cv::Point3f> obj = board.objectPoints();
  for (std::size_t v = 0; v < views.size(); ++v) {
    const StereoView& sv = views[v];
    ViewReport rep{sv.left_name, sv.right_name, false, 0, 0, ""};
    if (sv.left.empty() || sv.right.empty()) {
      rep.reason = "image missing or unreadable";
    } else if (size_l.width == 0 && sv.left.size() == sv.right.size()) {
      size_l = sv.left.size();
      size_r = sv.right.size();
    }
    if (rep.reason.empty() && sv.left.size() != sv.right.size()) {
      std::ostringstream s;
      s << "left " << sv.left.cols << "x" << sv.left.rows << " and right " << sv.right.cols << "x" << sv.right.rows
        << " images differ in size: both cameras must have the same resolution";
      rep.reason = s.str();
    }
    if (rep.reason.empty() && (sv.left.size() != size_l || sv.right.size() != size_r)) {
      std::ostringstream s;
      s << "image size " << sv.left.cols << "x" << sv.left.rows << " / " << sv.right.cols << "x" << sv.right.rows
        << " differs from the first pair's " << size_l.width << "x" << size_l.height << " / " << size_r.width << "x"
        << size_r.height;
      rep.reason = s.str();
    }
    if (rep.reason.empty()) {
      const BoardDetection dl = detectBoard(sv.left, board, o.corners);
      // The right image only when the left one has the board: a view without it costs one search, not two.
      const BoardDetection dr = dl.found ? detectBoard(sv.right, board, o.corners) : BoardDetection{};
      if (!dl.found || !dr.found) {
        rep.reason = !dl.found ? "left: " + dl.reason : "right: " + dr.reason;
      } else {
        // Corners seen in both images (all of them for full boards).
        std::vector<cv::Point2f> a, b;
        std::vector<cv::Point3f> o3;
        for (std::size_t i = 0; i < dl.ids.size(); ++i)
          for (std::size_t k = 0; k < dr.ids.size(); ++k)
            if (dl.ids[i] == dr.ids[k]) {
              a.push_back(dl.corners[i]);
              b.push_back(dr.corners[k]);
              o3.push_back(obj[static_cast<std::size_t>(dl.ids[i])]);
            }
        if (a.size() < kMinCornersPerView) {
          rep.reason = "only " + std::to_string(a.size()) + " board corners seen by both cameras (need " +
                       std::to_string(kMinCornersPerView) + ")";
        } else {
          pl.push_back(a);
          pr.push_back(b);
          po.push_back(o3);
          index.push_back(v);
          rep.used = true;
        }
      }
    }
    r.views.push_back(rep);
    if (o.on_view) o.on_view(v, views.size(), rep);
  }
  if (pl.empty() && !views.empty()) {
    r.reason = "the board (" + std::to_string(board.cols) + "x" + std::to_string(board.rows) +
               ") was found in none of the " + std::to_string(views.size()) +
               " stereo pair(s): check --board (COLSxROWS counts inner corners for a chessboard, e.g. 9x6 for "
               "10x7 squares) and that the images show the whole board";
    r.views_rejected = static_cast<int>(views.size());
    return r;
  }
  if (pl.size() < 3) {
    r.reason = "the board was found in only " + std::to_string(pl.size()) +
               " stereo pair(s); at least 3 are needed — check --board (inner corners) and the images";
    r.views_rejected = static_cast<int>(views.size() - pl.size());
    return r;
  }

  const int flags = modelFlags(o);
  auto reject = [&](const std::vector<double>& el, const std::vector<double>& er, const char* stage) {
    const double tl = std::max(o.outlier_factor * median(el), o.outlier_min_px);
    const double tr = std::max(o.outlier_factor * median(er), o.outlier_min_px);
    bool any = false;
    for (std::size_t k = el.size(); k-- > 0;) {
      if (el[k] <= tl && er[k] <= tr) continue;
      if (pl.size() <= 3) break;
      ViewReport& rep = r.views[index[k]];
      rep.used = false;
      char buf[200];
      std::snprintf(buf, sizeof buf, "%s: outlier view, per-view RMS %.3f / %.3f px above %.3f / %.3f px", stage,
                    el[k], er[k], tl, tr);
      rep.reason = buf;
      pl.erase(pl.begin() + static_cast<long>(k));
      pr.erase(pr.begin() + static_cast<long>(k));
      po.erase(po.begin() + static_cast<long>(k));
      index.erase(index.begin() + static_cast<long>(k));
      any = true;
    }
    return any;
  };

  // 1. Each camera alone; reject outlier views, recalibrate once.
  Mono ml = calibrateMono(po, pl, size_l, flags);
  Mono mr = calibrateMono(po, pr, size_r, flags);
  if (reject(ml.per_view, mr.per_view, "single-camera")) {
    ml = calibrateMono(po, pl, size_l, flags);
    mr = calibrateMono(po, pr, size_r, flags);
  }

  // 2. The pair.
  auto stereo = [&](cv::Mat& Kl, cv::Mat& Dl, cv::Mat& Kr, cv::Mat& Dr, cv::Mat& R, cv::Mat& T, cv::Mat& pve) {
    cv::Mat E, F;
    const int sflags = o.refine_intrinsics_in_stereo ? (flags | cv::CALIB_USE_INTRINSIC_GUESS) : cv::CALIB_FIX_INTRINSIC;
    return cv::stereoCalibrate(po, pl, pr, Kl, Dl, Kr, Dr, size_l, R, T, E, F, pve, sflags,
                               cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 200, 1e-12));
  };
  cv::Mat Kl = ml.K.clone(), Dl = ml.D.clone(), Kr = mr.K.clone(), Dr = mr.D.clone(), R, T, pve;
  double rms = stereo(Kl, Dl, Kr, Dr, R, T, pve);
  std::vector<double> el, er;
  auto split = [&] {
    el.clear();
    er.clear();
    for (int k = 0; k < pve.rows; ++k) {
      el.push_back(pve.at<double>(k, 0));
      er.push_back(pve.at<double>(k, 1));
    }
  };
  split();
  if (reject(el, er, "stereo")) {
    Kl = ml.K.clone(), Dl = ml.D.clone(), Kr = mr.K.clone(), Dr = mr.D.clone();
    ml = calibrateMono(po, pl, size_l, flags);
    mr = calibrateMono(po, pr, size_r, flags);
    Kl = ml.K.clone(), Dl = ml.D.clone(), Kr = mr.K.clone(), Dr = mr.D.clone();
    rms = stereo(Kl, Dl, Kr, Dr, R, T, pve);
    split();
  }
  for (std::size_t k = 0; k < index.size(); ++k) {
    r.views[index[k]].rms_left_px = el[k];
    r.views[index[k]].rms_right_px = er[k];
  }

  r.rms_left_px = ml.rms;
  r.rms_right_px = mr.rms;
  r.rms_px = rms;
  r.rig.left = toIntrinsics(Kl, Dl, size_l);
  r.rig.right = toIntrinsics(Kr, Dr, size_r);
  cv::cv2eigen(R, r.rig.R);
  r.rig.T = Eigen::Vector3d(T.at<double>(0), T.at<double>(1), T.at<double>(2));
  const auto [epi, epi_sample] = epipolarError(r.rig, pl, pr);
  r.epipolar_px = epi;
  r.epipolar_sample_px = epi_sample;
  r.rig.rms_px = rms;
  r.rig.epipolar_px = epi;
  r.views_used = static_cast<int>(pl.size());
  r.views_rejected = static_cast<int>(views.size()) - r.views_used;
  r.coverage_left = coverage(pl, size_l);
  r.coverage_right = coverage(pr, size_r);
  char buf[200];
  if (r.coverage_left < o.min_coverage || r.coverage_right < o.min_coverage) {
    std::snprintf(buf, sizeof buf,
                  "poor image coverage: board corners cover %.0f%% (left) / %.0f%% (right) of the image; add views "
                  "with the board near the corners and edges",
                  100 * r.coverage_left, 100 * r.coverage_right);
    r.warnings.push_back(buf);
  }
  if (r.views_used < 10) r.warnings.push_back("only " + std::to_string(r.views_used) + " views used; 15-30 are advisable");
  r.ok = std::isfinite(rms);
  if (!r.ok) r.reason = "stereo calibration did not converge";
  return r;
}

}  // namespace stewart::vision
