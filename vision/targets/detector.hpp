// Detection of ring-coded targets over a whole grey image, with decoding and a
// sub-pixel, perspective-corrected centre of the dot. See README.md.
//
// Pipeline (one pass per polarity):
//  1. candidates: adaptive threshold (box mean ± offset) on the image, reduced
//     by `decimation`, outer contours filtered by size and fill;
//  2. per candidate, at full resolution: dot and ground grey levels, sub-pixel
//     edge points of the dot along rays of the ellipse-normalised frame (mid-level
//     crossings), direct least-squares ellipse fit, twice;
//  3. concentric test: the gap annulus (r … 2r) must be uniform ground;
//  4. decoding: the ring (2r … 3r) sampled in the ellipse-normalised frame,
//     segment phase and two-level split of the N segment means; invalid codes and
//     ambiguous splits are rejected, never rounded to a neighbour;
//  5. perspective: the imaged ellipse centre of a circle of radius ρ is the image
//     of the plane point −ρ²·v (v fixed by the homography), so the centres of the
//     dot (ρ = r) and of the ring's inner (2r) and outer (3r) edges lie on a line,
//     linear in ρ²; the projected circle centre is its intercept at ρ = 0.
#pragma once

#include "vision/target_detection.hpp"
#include "vision/targets/dot_fit.hpp"
#include "vision/targets/ellipse.hpp"
#include "vision/targets/ring_code.hpp"

#include <opencv2/core.hpp>

#include <cmath>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace stewart::vision::targets {

struct DetectorOptions {
  int bits = 14;                                ///< N; see isSupportedBits()
  RingScheme scheme = RingScheme::Schneider;
  Polarity polarity = Polarity::Auto;
  bool decode = true;                           ///< false: plain dots (family PlainDot, id −1)
  double min_dot_diameter_px = 9;               ///< imaged dot, major axis
  double max_dot_diameter_px = 120;
  double max_axis_ratio = 3.6;                  ///< a/b; 60° tilt gives 2, 72° 3.24
  double min_contrast = 30;                     ///< dot vs ground, grey levels
  double threshold_offset = 0;                  ///< adaptive threshold offset; 0 = min_contrast/3
  int decimation = 0;                           ///< candidate search on an image reduced 1× or 2×; 0 = auto
  double min_code_margin = 0.25;                ///< separation of the two segment levels / contrast
  double max_edge_rms_px = 0.25;                ///< ellipse-fit residual limit (plus 3 % of b)
  double min_quality = 0.25;                    ///< detections below are rejected (weak fit and split)
  bool correct_perspective = true;              ///< step 5 above
  /// Step 2b: refine the dot's ellipse on the grey levels (dot_fit.hpp) instead of
  /// keeping the edge-point fit; its centre is free of the sub-pixel phase bias.
  /// Full detection only: refine(fast) (the tracker) keeps the edge-point fit.
  bool intensity_fit = true;
  int edge_rays = 64;
};

/// Why candidates were rejected in the last call (counters, for diagnostics).
struct RejectCounts {
  int candidates = 0, border = 0, contrast = 0, edge_fit = 0, gap = 0, ring = 0, ambiguous = 0, invalid_code = 0,
      duplicate = 0;  ///< one target found from several candidates (not an error: the best is kept)
  int geometry = 0;      ///< ring arcs not on the N-segment boundaries (e.g. a target of another N)
  int overlap = 0;       ///< detections whose rings overlap another one's dot (all of them withheld)
  int duplicate_id = 0;  ///< detections whose ID was read at another place in the same image too (all withheld)
  int ring_piece = 0;    ///< candidates in the code band of a larger target found before (its own code segments): not refined
  int dot_fit_fallbacks = 0;  ///< not a rejection: detections whose grey-level dot fit failed (edge-point ellipse kept)
};

/// Plane (units of the dot radius r, polar ρ, φ) → image map of one target's
/// ring: the affine ellipse-normalised frame, or the full homography from the
/// dot's ellipse and the ring's (the pencil's vanishing line m).
struct RingMap {
  Eigen::Matrix3d G = Eigen::Matrix3d::Identity();
  Eigen::Vector2d at(double rho, double phi) const { return at(rho, std::cos(phi), std::sin(phi)); }
  /// The same with cos φ and sin φ given.
  Eigen::Vector2d at(double rho, double cos_phi, double sin_phi) const {
    const Eigen::Vector3d p = G * Eigen::Vector3d(rho * cos_phi, rho * sin_phi, 1.0);
    return p.head<2>() / p.z();
  }
  static RingMap affine(const Ellipse& e);
  /// nullopt when m is not the vanishing line of a plane seen from its front.
  static std::optional<RingMap> fromPencil(const Ellipse& e, const Eigen::Vector3d& m);
};

/// One verified target near a guess (the tracker's entry point).
struct RefineResult {
  bool ok = false;
  const char* reason = "";        ///< why not, when !ok
  TargetDetection detection;
  Ellipse dot;                    ///< fitted dot ellipse (uncorrected centre)
  Polarity polarity = Polarity::Light;
  double dot_level = 0, ground_level = 0;
  /// !ok: the dot and its gap passed, its ring did not read (`dot` is set). Such a
  /// dot still tells resolve() where a target of another kind stands.
  bool ring_unread = false;
};

class RingTargetDetector {
 public:
  explicit RingTargetDetector(const DetectorOptions& options = {});
  const DetectorOptions& options() const { return options_; }
  const RingCodebook& codebook() const { return book_; }

  /// All targets of an 8-bit grey image (CV_8UC1), sorted by ID. The returned
  /// reference stays valid until the next call. Buffers are reused between calls.
  const Detections& detect(const cv::Mat& grey);
  /// Same within a region of interest; centres in full-image coordinates.
  const Detections& detect(const cv::Mat& grey, const cv::Rect& roi);

  /// The two halves of detect(): candidates and their refinement within `roi`
  /// (appended to `found`, full-image coordinates; rejects() accumulate), and the
  /// resolution of a list of such detections — one per target (the best),
  /// overlapping rings and duplicate IDs withheld — into the result (as detect()).
  /// ParallelRingDetector runs collect() on strips in threads and resolve() once.
  void collect(const cv::Mat& grey, const cv::Rect& roi, Detections& found);
  const Detections& resolve(Detections& found);
  void clearRejects() { rejects_ = RejectCounts{}; }

  /// Verifies and refines one target whose dot is roughly `guess` (polarity
  /// Light or Dark). `fast` uses one fitting iteration instead of two.
  RefineResult refine(const cv::Mat& grey, const Ellipse& guess, Polarity polarity, bool fast = false);

  const RejectCounts& rejects() const { return rejects_; }
  /// Detections of the last detect() whose ID was read at more than one place
  /// (each of them; none is in detect()'s result), sorted by ID.
  const Detections& duplicateIds() const { return duplicates_; }

 private:
  /// Radius (units of r) of the circle outside the code ring that must be ground.
  static constexpr double kOutsideRing = 3.55;
  /// Grey levels of a dot candidate: the dot (its centre and 0.3 of its radius) and
  /// the ground (the gap circle, 1.5 r); contrast = sign·(dot − ground).
  struct Levels {
    double dot = 0, ground = 0, contrast = 0;
    double mid() const { return 0.5 * (dot + ground); }
  };
  /// A failed step of refine(): the counter it adds to and why (reason null: passed).
  struct Rejection {
    int RejectCounts::*counter = nullptr;
    const char* reason = nullptr;
    explicit operator bool() const { return reason != nullptr; }
  };
  /// The dot's ellipse and centre covariance after refine()'s dot steps.
  struct DotEstimate {
    Ellipse ellipse;
    double rms = 0;               ///< edge-point fit residual (px)
    int points = 0;               ///< its edge points
    double var = 0;               ///< centre variance per axis (px²)
    Eigen::Matrix2d cov = Eigen::Matrix2d::Identity();
    bool fit_fallback = false;    ///< the grey-level fit failed: the edge-point ellipse is kept
  };
  /// A read of the code ring (readCode()).
  struct RingRead {
    std::uint32_t segments = 0;
    double phase = 0, margin = 1.0;
    const char* why = "";
    std::optional<int> id;
    RingMap map;                          ///< the frame the code was read through
    Eigen::Vector3d m0{0.0, 0.0, 1.0};    ///< the pencil's start for step 5
  };

  // refine()'s steps, in order (detector_refine.cpp, detector_ring.cpp).
  RefineResult rejected(RefineResult r, const Rejection& why);
  Levels measureLevels(const cv::Mat& grey, const Ellipse& e, double sign) const;
  Rejection gapPrecheck(const cv::Mat& grey, const Ellipse& e, const Levels& lv, double sign) const;
  /// Coarse and fine edge-point ellipse (fast: one fit), the levels re-measured between them.
  Rejection fitDotEdges(const cv::Mat& grey, double sign, bool fast, Levels& lv, DotEstimate& dot);
  Rejection concentricTest(const cv::Mat& grey, const Ellipse& e, const Levels& lv, double sign) const;
  /// Step 2b (not when fast): the grey-level ellipse and its covariance; sets edge_blur_px_.
  void fitDotGreyLevels(const cv::Mat& grey, const Levels& lv, bool fast, DotEstimate& dot);
  /// Step 4: the ring read in the affine frame, then (when that fails or the view is
  /// steep, not when fast) through the full homography from pencilFromRays().
  bool readCode(const cv::Mat& grey, const Ellipse& e, const Levels& lv, double sign, bool fast, RingRead& rr);
  /// One read through `map`: code, ID, ring edges (ringEdges(): pts_) and their radii.
  bool readRing(const cv::Mat& grey, const Ellipse& e, const Levels& lv, double sign, const RingMap& map,
                RingRead& rr);
  Rejection ringRejection(const RingRead& rr) const;
  /// The detection of a plain dot (PlainDot, id −1) from the dot's estimate.
  static void setDot(const DotEstimate& dot, TargetDetection& d);
  /// Its ID and code from the ring's read, and the centre of step 5.
  void setCode(const RingRead& rr, const DotEstimate& dot, TargetDetection& d);

  void findCandidates(const cv::Mat& grey, Polarity polarity);
  /// Code band (ρ, units of a dot's radius, in its ellipse frame; 2 … 3 with room for a candidate's ellipse).
  static constexpr double kBandInner = 1.6, kBandOuter = 3.4;
  static bool inCodeBand(const Ellipse& e, const Eigen::Vector2d& p);
  /// A candidate in the code band of a larger target in found[first …] (not an unread dot).
  static bool isOwnRingPiece(const Ellipse& p, const Eigen::Vector2d& offset, std::size_t first,
                             const Detections& found);
  /// refine() on candidate i unless a target was found on its dot already; into `found` from index `first` on.
  void refineCandidate(const cv::Mat& grey, std::size_t i, const Eigen::Vector2d& offset, std::size_t first,
                       Detections& found);
  void addComponents(const cv::Mat& src, const std::vector<std::vector<cv::Point>>& contours, int dec, double dmin,
                     double dmax, Polarity polarity, bool allow_split, cv::Point offset);
  /// window > 0: edge points only within `window` of the ellipse (ρ units), see findEdge().
  bool fitDot(const cv::Mat& grey, Ellipse& e, double level, double sign, int rays, double& rms, int& n,
              double step_px = 0.35, double window = 0);
  bool decodeRing(const cv::Mat& grey, const RingMap& map, double ground, double contrast, double sign,
                  std::uint32_t& segments_out, double& phase_out, double& margin_out, const char*& reason);
  /// The transitions of the ring's angular profile (profile_, read with `segments`
  /// from sample `phase_sample` on) into transitions_, corrected for the band's blur.
  void ringTransitions(const RingMap& map, int phase_sample, std::uint32_t segments);
  bool ringEdges(const cv::Mat& grey, const Ellipse& e, const RingMap& map, double level, double sign,
                 std::uint32_t segments, double phase);
  std::optional<Eigen::Vector3d> pencilFromRays(const cv::Mat& grey, const Ellipse& e, double level, double sign);
  const char* checkRingRadii() const;  ///< on ringEdges()' points
  /// Step 5 on ringEdges()' points of this target.
  Eigen::Vector2d perspectiveCentre(const Ellipse& e, const Eigen::Vector3d& m0, double dot_var, Eigen::Matrix2d& cov);

  DetectorOptions options_;
  RingCodebook book_;
  RejectCounts rejects_;
  // Workspace, reused between calls.
  cv::Mat small_, tiny_, tiny_mean_, up_, mean_, mask_, split_mask_;
  std::vector<std::uint16_t> block_sums_;  ///< findCandidates()' block means
  std::vector<std::vector<cv::Point>> contours_, split_contours_, split_parts_;
  std::vector<cv::Vec4i> hierarchy_, split_hierarchy_;
  cv::Rect split_parent_;
  std::vector<Ellipse> cand_;
  std::vector<Polarity> cand_pol_;
  std::vector<Eigen::Vector2d> pts_;
  std::vector<float> profile_, corrected_;
  double edge_blur_px_ = 0;  ///< this target's dot edge blur (dot_fit.hpp), for the ring's geometry
  std::vector<double> pencil_k_, plane_r_;
  std::vector<DotPixel> dot_pixels_;
  Detections found_, out_, duplicates_, unread_;
  std::vector<double> transitions_;
  std::vector<char> conflict_;
  bool geometry_failed_ = false;
  bool mean_ready_ = false;  ///< small_ and mean_ hold this collect()'s image
  std::vector<double> quality_;
};

}  // namespace stewart::vision::targets
