// Stereo calibration from views of a planar board (the paper's §4 Step 1,
// calibration panel): corner detection and refinement, each camera calibrated
// first (with per-view outlier rejection), then the pair.
#pragma once

#include "vision/stereo/camera_model.hpp"

#include <opencv2/core.hpp>

#include <functional>
#include <string>
#include <vector>

namespace stewart::vision {

/// Calibration board. Text form (CLI `--board`):
///   chessboard:COLSxROWS:SQUARE_MM     inner corners, e.g. chessboard:9x6:25
///   circles:COLSxROWS:PITCH_MM         symmetric grid of circles
///   acircles:COLSxROWS:PITCH_MM        asymmetric grid (OpenCV's layout)
///   charuco:SQUARESXxSQUARESY:SQUARE_MM:MARKER_MM[:DICT]   ChArUco (OpenCV's
///                                      CharucoBoard; DICT default DICT_5X5_100);
///                                      partial views are used
struct BoardSpec {
  enum class Kind { Chessboard, Circles, AsymmetricCircles, Charuco };
  Kind kind = Kind::Chessboard;
  int cols = 0, rows = 0;  ///< inner corners / circles; squares for ChArUco
  double square_mm = 0;
  double marker_mm = 0;                    ///< ChArUco only
  std::string dictionary = "DICT_5X5_100";  ///< ChArUco only
  int cornerCols() const;  ///< corners per row (cols − 1 for ChArUco)
  int cornerRows() const;
  /// Board frame, z = 0, mm; index = corner ID (row-major).
  std::vector<cv::Point3f> objectPoints() const;
};

/// OpenCV's predefined ArUco dictionary of a name ("DICT_5X5_100" or "5X5_100"); −1 if unknown.
int arucoDictionary(const std::string& name);

/// Fewest board corners a view must show in both images.
inline constexpr std::size_t kMinCornersPerView = 6;

struct BoardParse {
  bool ok = false;
  BoardSpec board;
  std::string reason;
};
BoardParse parseBoardSpec(const std::string& text);

/// Detection of the board in one image, with sub-pixel refinement.
struct BoardDetection {
  bool found = false;
  std::vector<cv::Point2f> corners;
  std::vector<int> ids;  ///< corner IDs (index into BoardSpec::objectPoints())
  std::string reason;  ///< when !found
  /// Chessboards: the slow full search of cv::findChessboardCorners ran (the fast check found
  /// chessboard-like corners). Counted by the tests: an image without a board must not get it.
  bool full_search = false;
};

/// Smallest distance (px) between grid-adjacent corners of a detected board.
double smallestSquarePx(const std::vector<cv::Point2f>& corners, const std::vector<int>& ids, const BoardSpec& board);
/// Largest cornerSubPix half window a board allows: kMaxWindowFraction of the
/// smallest imaged square (the window must stay inside the four squares around
/// the corner, with a margin for blur and perspective).
inline constexpr double kMaxWindowFraction = 0.45;
int autoRefineHalfWindow(const std::vector<cv::Point2f>& corners, const std::vector<int>& ids, const BoardSpec& board);

struct CornerOptions {
  /// cornerSubPix half window (px): the window is (2w+1)², limited per image by
  /// autoRefineHalfWindow; 0 turns refinement off. OpenCV's stereo_calib sample
  /// uses 5 (11×11); 7 (15×15) averages the gradient constraint over more edge
  /// pixels and measured best on the opencv-doc pairs (vision/stereo/README.md).
  int refine_half_window = 7;
  /// Use the sector-based detector cv::findChessboardCornersSB (more accurate
  /// corners on blurred boards) before the classic detector.
  bool sector_based = false;
};
BoardDetection detectBoard(const cv::Mat& grey, const BoardSpec& board, const CornerOptions& o = {});

struct ViewReport {
  std::string left, right;  ///< file names (or labels)
  bool used = false;
  double rms_left_px = 0, rms_right_px = 0;  ///< per-view reprojection RMS (final model)
  std::string reason;                        ///< why not used
};

struct StereoCalibrationOptions {
  CornerOptions corners;
  bool rational_model = false;       ///< k4–k6 (cv::CALIB_RATIONAL_MODEL)
  bool fix_k3 = false;               ///< k3 = 0
  bool zero_tangent = false;         ///< p1 = p2 = 0
  bool fix_aspect_ratio = false;     ///< fx = fy
  bool fix_principal_point = false;  ///< (cx, cy) at the image centre
  /// Views whose per-view RMS exceeds max(outlier_factor × median, outlier_min_px)
  /// are rejected and the camera recalibrated (once per camera and for the pair).
  double outlier_factor = 3.0;
  double outlier_min_px = 0.3;
  /// Stereo step: refine intrinsics jointly with R, T (true) or keep the
  /// per-camera intrinsics fixed (false).
  bool refine_intrinsics_in_stereo = true;
  /// Warn when the board corners cover less than this fraction of the image
  /// (area of the union of corner cells on a 16×12 grid).
  double min_coverage = 0.5;
  /// Called after each view's detection (view index from 0, number of views, its report): the
  /// CLI prints progress per view with it.
  std::function<void(std::size_t, std::size_t, const ViewReport&)> on_view;
};

struct StereoCalibrationResult {
  bool ok = false;
  std::string reason;  ///< when !ok
  StereoRig rig;
  double rms_left_px = 0, rms_right_px = 0;  ///< single-camera calibrations
  double rms_px = 0;                         ///< stereo RMS reprojection error (both cameras)
  /// Mean distance of the undistorted corners to the epipolar line of their
  /// correspondent (px), over both directions.
  double epipolar_px = 0;
  /// The same figure as OpenCV's stereo_calib sample prints: per point the
  /// sum of both directions' distances, averaged over points (= 2 × epipolar_px).
  double epipolar_sample_px = 0;
  int views_used = 0, views_rejected = 0;
  double coverage_left = 0, coverage_right = 0;
  std::vector<ViewReport> views;
  std::vector<std::string> warnings;
};

/// Input views: pairs of grey images with labels (file names).
struct StereoView {
  std::string left_name, right_name;
  cv::Mat left, right;
};

StereoCalibrationResult calibrateStereo(const std::vector<StereoView>& views, const BoardSpec& board,
                                        const StereoCalibrationOptions& o = {});

/// Epipolar figures of a calibrated rig on corresponding pixel sets
/// (both directions, undistorted coordinates): {mean per direction, sample figure}.
std::pair<double, double> epipolarError(const StereoRig& rig, const std::vector<std::vector<cv::Point2f>>& left,
                                        const std::vector<std::vector<cv::Point2f>>& right);

}  // namespace stewart::vision
