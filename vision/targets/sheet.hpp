// Printable sheets of ring-coded targets at 1:1 scale (SVG, or a PNG raster at
// a given DPI), each target labelled with its ID, with a scale bar to check
// the printer's scale. Used by `stewart targets generate`.
#pragma once

#include "vision/targets/detector.hpp"
#include "vision/targets/ring_code.hpp"

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <string>
#include <utility>
#include <vector>

namespace stewart::vision::targets {

struct SheetOptions {
  int bits = 14;
  RingScheme scheme = RingScheme::Schneider;
  std::vector<int> ids;
  double dot_mm = 5.0;                 ///< dot diameter (2r)
  double dpi = 300;                    ///< PNG only
  Polarity polarity = Polarity::Light; ///< Light: light targets on dark squares; Dark: dark on white paper
  double page_width_mm = 210;          ///< the height grows to fit all targets
  double margin_mm = 10;
};

struct SheetLayout {
  double width_mm = 0, height_mm = 0;
  double cell_mm = 0;                                      ///< target cell pitch
  double ground_mm = 0;                                    ///< side of each target's ground square
  std::vector<std::pair<int, Eigen::Vector2d>> centres_mm; ///< ID → dot centre on the sheet
  Eigen::Vector2d scale_bar_mm = Eigen::Vector2d::Zero();  ///< left end of the bar
  double scale_bar_length_mm = 100;
};

/// Checks the options; an empty string when usable, else what is wrong and what to do.
std::string checkSheetOptions(const SheetOptions& o);

SheetLayout layoutSheet(const SheetOptions& o);
std::string sheetSvg(const SheetOptions& o);
/// 8-bit grey raster at o.dpi (precondition: checkSheetOptions(o) is empty).
cv::Mat sheetRaster(const SheetOptions& o);

}  // namespace stewart::vision::targets
