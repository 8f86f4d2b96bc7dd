#include "vision/targets/sheet.hpp"

#include "kinematics/small_math.hpp"

#include "vision/targets/renderer.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>

namespace stewart::vision::targets {
namespace {


std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4f", v);
  return b;
}

}  // namespace

std::string checkSheetOptions(const SheetOptions& o) {
  if (!isSupportedBits(o.bits)) return "--bits " + std::to_string(o.bits) + ": unsupported; use 8, 10, 12, 14 or 16";
  if (o.ids.empty()) return "--ids: no target IDs given; e.g. --ids 15-18,36-39,53-56";
  const RingCodebook book(o.bits, o.scheme);
  std::set<int> seen;
  for (const int id : o.ids) {
    if (!book.codeOf(id))
      return "--ids: ID " + std::to_string(id) + " does not exist for N = " + std::to_string(o.bits) + " (" +
             toString(o.scheme) + (o.scheme == RingScheme::Schneider ? "; valid IDs 1-" + std::to_string(book.size())
                                                                      : "; an ID is a code that is its own smallest rotation") +
             ")";
    if (!seen.insert(id).second) return "--ids: ID " + std::to_string(id) + " is listed twice";
  }
  if (!(o.dot_mm > 0) || o.dot_mm > 100) return "--dot-mm: the dot diameter must be in (0, 100] mm";
  if (!(o.dpi >= 50 && o.dpi <= 2400)) return "--dpi: use 50 … 2400";
  if (o.polarity == Polarity::Auto) return "--polarity: choose light or dark for printing";
  const double cell = 4.5 * o.dot_mm + 4.0;
  if (o.page_width_mm - 2 * o.margin_mm < cell) return "the page is too narrow for one target of this size";
  return "";
}

SheetLayout layoutSheet(const SheetOptions& o) {
  SheetLayout L;
  const double r = o.dot_mm / 2;
  L.ground_mm = 7.6 * r;                         // ring radius 3r plus a ground border
  L.cell_mm = L.ground_mm + std::max(4.0, r);    // room for the label
  const int cols = std::max(1, static_cast<int>((o.page_width_mm - 2 * o.margin_mm) / L.cell_mm));
  const int rows = (static_cast<int>(o.ids.size()) + cols - 1) / cols;
  L.width_mm = o.page_width_mm;
  for (std::size_t i = 0; i < o.ids.size(); ++i) {
    const int c = static_cast<int>(i) % cols, rr = static_cast<int>(i) / cols;
    L.centres_mm.emplace_back(o.ids[i], Eigen::Vector2d(o.margin_mm + (c + 0.5) * L.cell_mm,
                                                        o.margin_mm + rr * L.cell_mm + 0.5 * L.ground_mm));
  }
  L.scale_bar_length_mm = std::min(100.0, std::floor((o.page_width_mm - 2 * o.margin_mm) / 10) * 10);
  L.scale_bar_mm = Eigen::Vector2d(o.margin_mm, o.margin_mm + rows * L.cell_mm + 6);
  L.height_mm = L.scale_bar_mm.y() + 12 + o.margin_mm;
  return L;
}

std::string sheetSvg(const SheetOptions& o) {
  const SheetLayout L = layoutSheet(o);
  const RingCodebook book(o.bits, o.scheme);
  const bool light = o.polarity == Polarity::Light;
  const char* ink = light ? "#ffffff" : "#000000";
  const double r = o.dot_mm / 2;
  std::ostringstream s;
  s << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << num(L.width_mm) << "mm\" height=\"" << num(L.height_mm)
    << "mm\" viewBox=\"0 0 " << num(L.width_mm) << " " << num(L.height_mm) << "\">\n"
    << "<!-- stewart-calib ring-coded targets: scheme " << toString(o.scheme) << ", N = " << o.bits << ", dot "
    << num(o.dot_mm) << " mm, " << (light ? "light on dark" : "dark on light") << "; print at 100 % -->\n"
    << "<rect x=\"0\" y=\"0\" width=\"" << num(L.width_mm) << "\" height=\"" << num(L.height_mm)
    << "\" fill=\"#ffffff\"/>\n";
  for (const auto& [id, c] : L.centres_mm) {
    s << "<g id=\"target-" << id << "\">\n";
    if (light)
      s << "<rect x=\"" << num(c.x() - L.ground_mm / 2) << "\" y=\"" << num(c.y() - L.ground_mm / 2) << "\" width=\""
        << num(L.ground_mm) << "\" height=\"" << num(L.ground_mm) << "\" fill=\"#000000\"/>\n";
    s << "<circle cx=\"" << num(c.x()) << "\" cy=\"" << num(c.y()) << "\" r=\"" << num(r) << "\" fill=\"" << ink
      << "\"/>\n";
    const std::uint32_t seg = book.segmentsOf(*book.codeOf(id));
    for (int k = 0; k < o.bits; ++k) {
      if (!((seg >> k) & 1u)) continue;
      // Segment k spans [k, k+1)·360°/N from the x-axis toward the y-axis (y down).
      const double a0 = kTwoPi * k / o.bits, a1 = kTwoPi * (k + 1) / o.bits;
      const auto& centre = c;  // C++17 lambdas cannot capture a structured binding
      auto P = [&](double rad, double a) {
        return num(centre.x() + rad * std::cos(a)) + "," + num(centre.y() + rad * std::sin(a));
      };
      s << "<path d=\"M" << P(3 * r, a0) << " A" << num(3 * r) << "," << num(3 * r) << " 0 0 1 " << P(3 * r, a1)
        << " L" << P(2 * r, a1) << " A" << num(2 * r) << "," << num(2 * r) << " 0 0 0 " << P(2 * r, a0)
        << " Z\" fill=\"" << ink << "\"/>\n";
    }
    s << "<text x=\"" << num(c.x()) << "\" y=\"" << num(c.y() + L.ground_mm / 2 + std::max(3.0, 0.8 * r))
      << "\" font-family=\"sans-serif\" font-size=\"" << num(std::max(2.5, 0.7 * r))
      << "\" text-anchor=\"middle\" fill=\"#000000\">" << id << "</text>\n</g>\n";
  }
  const double bx = L.scale_bar_mm.x(), by = L.scale_bar_mm.y(), len = L.scale_bar_length_mm;
  s << "<g id=\"scale-bar\"><rect x=\"" << num(bx) << "\" y=\"" << num(by) << "\" width=\"" << num(len)
    << "\" height=\"1\" fill=\"#000000\"/>\n";
  for (int t = 0; t <= static_cast<int>(len / 10); ++t)
    s << "<rect x=\"" << num(bx + 10 * t - 0.15) << "\" y=\"" << num(by - 2) << "\" width=\"0.3\" height=\"3\" fill=\"#000000\"/>\n";
  s << "<text x=\"" << num(bx) << "\" y=\"" << num(by + 6) << "\" font-family=\"sans-serif\" font-size=\"3\">"
    << num(len).substr(0, num(len).find('.')) << " mm (ticks every 10 mm): check with a ruler that the print is 1:1</text></g>\n"
    << "</svg>\n";
  return s.str();
}

cv::Mat sheetRaster(const SheetOptions& o) {
  const SheetLayout L = layoutSheet(o);
  const RingCodebook book(o.bits, o.scheme);
  const bool light = o.polarity == Polarity::Light;
  const double ppm = o.dpi / 25.4;  // pixels per mm
  const cv::Size size(static_cast<int>(std::ceil(L.width_mm * ppm)), static_cast<int>(std::ceil(L.height_mm * ppm)));
  cv::Mat canvas = makeCanvas(size, 255.0);
  // Pixel (u, v) covers [u − ½, u + ½]·(1/ppm) mm: sheet point (x, y) mm ↦ (x·ppm − ½, y·ppm − ½).
  auto toPx = [&](double mm) { return mm * ppm - 0.5; };
  for (const auto& [id, c] : L.centres_mm) {
    if (light) {
      const cv::Point p0(static_cast<int>(std::lround(toPx(c.x() - L.ground_mm / 2))),
                         static_cast<int>(std::lround(toPx(c.y() - L.ground_mm / 2))));
      const int side = static_cast<int>(std::lround(L.ground_mm * ppm));
      cv::rectangle(canvas, cv::Rect(p0.x, p0.y, side, side), cv::Scalar(0.0), cv::FILLED);
    }
    Eigen::Matrix3d H = Eigen::Matrix3d::Identity();
    H(0, 0) = H(1, 1) = ppm;
    H(0, 2) = toPx(c.x());
    H(1, 2) = toPx(c.y());
    paintRingTarget(canvas, ringTarget(book, id, o.dot_mm / 2), H, light ? 255.0 : 0.0, 4);
    const std::string label = std::to_string(id);
    const double font = std::max(0.4, 0.12 * o.dot_mm * ppm / 10.0);
    int base = 0;
    const cv::Size ts = cv::getTextSize(label, cv::FONT_HERSHEY_SIMPLEX, font, 1, &base);
    cv::putText(canvas, label,
                cv::Point(static_cast<int>(toPx(c.x()) - ts.width / 2),
                          static_cast<int>(toPx(c.y() + L.ground_mm / 2) + ts.height + 0.1 * L.ground_mm * ppm / 4)),
                cv::FONT_HERSHEY_SIMPLEX, font, cv::Scalar(0.0), std::max(1, static_cast<int>(font * 2)), cv::LINE_AA);
  }
  const double bx = toPx(L.scale_bar_mm.x()), by = toPx(L.scale_bar_mm.y());
  cv::rectangle(canvas, cv::Rect(static_cast<int>(bx), static_cast<int>(by), static_cast<int>(L.scale_bar_length_mm * ppm),
                                 std::max(1, static_cast<int>(ppm))),
                cv::Scalar(0.0), cv::FILLED);
  for (int t = 0; t <= static_cast<int>(L.scale_bar_length_mm / 10); ++t)
    cv::rectangle(canvas, cv::Rect(static_cast<int>(bx + 10 * t * ppm), static_cast<int>(by - 2 * ppm),
                                   std::max(1, static_cast<int>(0.3 * ppm)), static_cast<int>(3 * ppm)),
                  cv::Scalar(0.0), cv::FILLED);
  cv::putText(canvas, std::to_string(static_cast<int>(L.scale_bar_length_mm)) + " mm: check the print is 1:1",
              cv::Point(static_cast<int>(bx), static_cast<int>(by + 7 * ppm)), cv::FONT_HERSHEY_SIMPLEX,
              std::max(0.4, 0.1 * ppm), cv::Scalar(0.0), std::max(1, static_cast<int>(0.2 * ppm)), cv::LINE_AA);
  return finishImage(canvas, {});
}

}  // namespace stewart::vision::targets
