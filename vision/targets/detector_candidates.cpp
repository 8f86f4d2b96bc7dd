// Step 1 of the detector: dot candidates from an adaptive threshold (README.md).
#include "vision/targets/detector.hpp"

#include <opencv2/core/hal/intrin.hpp>
#include <opencv2/imgproc.hpp>


#include <algorithm>
#include <cmath>

namespace stewart::vision::targets {
namespace {

// Means of the f×f blocks of src (f = 4 or 8; dst (src.cols/f)×(src.rows/f)), rounded to the nearest
// integer, halves to even: what cv::resize(INTER_AREA) gives for an integer factor other than 2 — it
// sums each block and rounds sum·(1/f²) with cvRound — at a fraction of its cost (column sums of f rows
// first, in a loop the compiler vectorises). `sums`: workspace (no allocation once grown).
void blockMeans(const cv::Mat& src, int f, cv::Mat& dst, std::vector<std::uint16_t>& sums) {
  const int tw = src.cols / f, th = src.rows / f, w = tw * f;
  const int shift = f == 8 ? 6 : 4, half = 1 << (shift - 1), low = (1 << shift) - 1;
  dst.create(th, tw, CV_8UC1);
  sums.resize(static_cast<std::size_t>(w));
  std::uint16_t* s = sums.data();
  for (int by = 0; by < th; ++by) {
    int x0 = 0;
#if CV_SIMD128
    for (; x0 + 16 <= w; x0 += 16) {
      cv::v_uint16x8 lo = cv::v_setzero_u16(), hi = lo;
      for (int k = 0; k < f; ++k) {
        cv::v_uint16x8 a, b;
        cv::v_expand(cv::v_load(src.ptr<unsigned char>(by * f + k) + x0), a, b);
        lo += a;
        hi += b;
      }
      cv::v_store(s + x0, lo);
      cv::v_store(s + x0 + 8, hi);
    }
#endif
    for (int x = x0; x < w; ++x) {
      int sum = 0;
      for (int k = 0; k < f; ++k) sum += src.ptr<unsigned char>(by * f + k)[x];
      s[x] = static_cast<std::uint16_t>(sum);
    }
    unsigned char* out = dst.ptr<unsigned char>(by);
    for (int bx = 0; bx < tw; ++bx) {
      int sum = 0;  // ≤ 64·255
      for (int k = 0; k < f; ++k) sum += s[bx * f + k];
      const int q = sum >> shift, rem = sum & low;
      out[bx] = static_cast<unsigned char>(q + (rem > half || (rem == half && (q & 1))));
    }
  }
}

// mask = 255 where src > M + off (light) or src < M − off (dark), else 0, with M replicated past its last
// column and row (the interpolated block means can be smaller than src): what cv::add / cv::subtract of
// cv::Scalar(off) and then cv::compare give after cv::copyMakeBorder(BORDER_REPLICATE), in one pass.
// The threshold of each mean level is taken from cv::add / cv::subtract itself (a table of the 256
// levels); when it is a saturated shift by k levels (off integral, or rounded alike for every level),
// the rows run in SIMD with saturating arithmetic.
void thresholdAgainstMean(const cv::Mat& src, const cv::Mat& M, double off, bool light, cv::Mat& mask) {
  unsigned char levels[256], table[256];
  for (int m = 0; m < 256; ++m) levels[m] = static_cast<unsigned char>(m);
  const cv::Mat lv(1, 256, CV_8UC1, levels);
  cv::Mat tb(1, 256, CV_8UC1, table);
  if (light)
    cv::add(lv, cv::Scalar(off), tb);
  else
    cv::subtract(lv, cv::Scalar(off), tb);
  const int k = light ? table[0] : 255 - table[255];
  bool shift = true;
  for (int m = 0; m < 256 && shift; ++m)
    shift = table[m] == (light ? std::min(255, m + k) : std::max(0, m - k));
  mask.create(src.size(), CV_8UC1);
  const int mw = std::min(M.cols, src.cols);
  for (int y = 0; y < src.rows; ++y) {
    const unsigned char* s = src.ptr<unsigned char>(y);
    const unsigned char* mr = M.ptr<unsigned char>(std::min(y, M.rows - 1));
    unsigned char* out = mask.ptr<unsigned char>(y);
    int x = 0;
#if CV_SIMD128
    if (shift) {
      const cv::v_uint8x16 vk = cv::v_setall_u8(static_cast<unsigned char>(k));
      for (; x + 16 <= mw; x += 16) {
        const cv::v_uint8x16 vs = cv::v_load(s + x), vm = cv::v_load(mr + x);
        cv::v_store(out + x, light ? cv::v_uint8x16(vs > (vm + vk)) : cv::v_uint8x16(vs < (vm - vk)));
      }
    }
#endif
    for (; x < src.cols; ++x) {
      const unsigned char t = table[mr[std::min(x, mw - 1)]];
      out[x] = (light ? s[x] > t : s[x] < t) ? 255 : 0;
    }
  }
}

}  // namespace

void RingTargetDetector::findCandidates(const cv::Mat& grey, Polarity polarity) {
  const int dec = options_.decimation > 0
                      ? std::min(options_.decimation, 2)
                      : (grey.total() >= 1000000 && options_.min_dot_diameter_px >= 14 ? 2 : 1);
  const cv::Mat* src = dec == 2 ? &small_ : &grey;
  // The reduced image and the local mean serve both polarities of one collect().
  if (dec == 2 && !mean_ready_) cv::resize(grey, small_, cv::Size(grey.cols / 2, grey.rows / 2), 0, 0, cv::INTER_AREA);
  const double dmin = options_.min_dot_diameter_px / dec, dmax = options_.max_dot_diameter_px / dec;
  int win = static_cast<int>(std::lround(2.5 * dmax)) | 1;
  win = std::clamp(win, 7, 255);
  // The box mean over `win` px is smooth at the scale of the window: it is taken
  // on src reduced f× (window win/f ≥ 9, f ≤ win/8) and interpolated back, which
  // costs a fraction of the full-resolution box filter.
  int f = 1;
  while (f < 8 && win >= 16 * f && src->cols >= 64 * f && src->rows >= 64 * f) f *= 2;
  if (!mean_ready_ && f == 1) {
    cv::blur(*src, mean_, cv::Size(win, win), cv::Point(-1, -1), cv::BORDER_REPLICATE);
  } else if (!mean_ready_) {  // exact factors (f×f blocks from the top left): shifts by multiples of f·dec give the same mean
    const int tw = src->cols / f, th = src->rows / f;
    if (f == 2)
      cv::resize((*src)(cv::Rect(0, 0, tw * f, th * f)), tiny_, cv::Size(tw, th), 0, 0, cv::INTER_AREA);
    else
      blockMeans(*src, f, tiny_, block_sums_);
    const int wt = std::max(3, (win / f) | 1);
    cv::blur(tiny_, tiny_mean_, cv::Size(wt, wt), cv::Point(-1, -1), cv::BORDER_REPLICATE);
    cv::resize(tiny_mean_, up_, cv::Size(tw * f, th * f), 0, 0, cv::INTER_LINEAR);
  }
  mean_ready_ = true;
  const double off = options_.threshold_offset > 0 ? options_.threshold_offset : std::max(4.0, options_.min_contrast / 3);
  // f > 1: the mean is up_, replicated over the last src.cols − tw·f columns and rows.
  thresholdAgainstMean(*src, f == 1 ? mean_ : up_, off, polarity == Polarity::Light, mask_);
  // Outer boundaries of every component, also of those inside another's hole
  // (RETR_CCOMP puts them at the top level; hole boundaries have a parent).
  cv::findContours(mask_, contours_, hierarchy_, cv::RETR_CCOMP, cv::CHAIN_APPROX_NONE);
  addComponents(*src, contours_, dec, dmin, dmax, polarity, true, cv::Point(0, 0));
}

// Filters the outer contours of a threshold mask into dot candidates. A
// component large enough to be a dot merged with its code ring (blur closes the
// gap) is also split once by Otsu's threshold within its bounding box.
void RingTargetDetector::addComponents(const cv::Mat& src, const std::vector<std::vector<cv::Point>>& contours,
                                       int dec, double dmin, double dmax, Polarity polarity, bool allow_split,
                                       cv::Point offset) {
  for (std::size_t ci = 0; ci < contours.size(); ++ci) {
    if (allow_split && hierarchy_[ci][3] >= 0) continue;  // a hole's boundary
    const auto& c = contours[ci];
    const cv::Rect box = cv::boundingRect(c);
    const int w = box.width, h = box.height;
    if (!allow_split && offset != cv::Point(0, 0) && w >= split_parent_.width - 2 && h >= split_parent_.height - 2)
      continue;  // the split did not split: the parent was already considered
    const int big = std::max(w, h), lit = std::min(w, h);
    if (big < 0.7 * dmin || lit < 2) continue;
    // Green's-theorem moments of the boundary polygon (through the boundary
    // pixels' centres); by Pick's theorem the pixel count is A + B/2 + 1.
    const cv::Moments mo = cv::moments(c);
    const double area = mo.m00 + 0.5 * static_cast<double>(c.size()) + 1.0;
    const double fill = area / (static_cast<double>(w) * h);
    const bool dot_like = big <= 1.3 * dmax + 2 && big <= (options_.max_axis_ratio * 1.3) * lit + 2 &&
                          fill >= 0.35 && fill <= 1.0;
    if (allow_split && big <= 3.3 * (1.3 * dmax + 2) && big >= 2 * dmin) {
      const cv::Rect roi(offset.x + box.x, offset.y + box.y, w, h);
      split_parent_ = roi;
      cv::threshold(src(roi), split_mask_, 0, 255,
                    (polarity == Polarity::Light ? cv::THRESH_BINARY : cv::THRESH_BINARY_INV) | cv::THRESH_OTSU);
      cv::findContours(split_mask_, split_contours_, split_hierarchy_, cv::RETR_CCOMP, cv::CHAIN_APPROX_NONE);
      split_parts_.clear();
      for (std::size_t k = 0; k < split_contours_.size(); ++k)
        if (split_hierarchy_[k][3] < 0) split_parts_.push_back(std::move(split_contours_[k]));
      addComponents(src, split_parts_, dec, dmin, dmax, polarity, false, roi.tl());
    }
    if (!dot_like || !(mo.m00 > 0)) continue;
    const double mx = mo.m10 / mo.m00, my = mo.m01 / mo.m00;
    // Second moments: the axes from the eigenvalues, the major along the larger one's eigenvector.
    const SymmetricEigen2 es = symmetricEigen2(mo.mu20 / mo.m00, mo.mu11 / mo.m00, mo.mu02 / mo.m00);
    if (!(es.lo > 0)) continue;
    Ellipse e;
    e.centre = Eigen::Vector2d((mx + offset.x) * dec + 0.5 * (dec - 1), (my + offset.y) * dec + 0.5 * (dec - 1));
    // The polygon runs through boundary pixel centres: add half a pixel.
    e.a = (2 * std::sqrt(es.hi) + 0.5) * dec;
    e.b = (2 * std::sqrt(es.lo) + 0.5) * dec;
    e.theta = es.angle;
    cand_.push_back(e);
    cand_pol_.push_back(polarity);
  }
}

}  // namespace stewart::vision::targets
