// Bringing any input image to the 8-bit single-channel form the detectors
// use, with a clear reason when that is not possible.
#pragma once

#include <opencv2/core.hpp>

#include <string>

namespace stewart::vision {

struct GreyResult {
  bool ok = false;
  cv::Mat grey;        ///< CV_8UC1; shares the input's data when it already was 8-bit grey
  std::string reason;  ///< why not, when !ok
  bool converted = false;
};

/// Accepts 8-bit grey (no copy), 8-bit BGR / BGRA (converted), 16-bit grey
/// (scaled by 1/256 when `allow_16bit`, else refused). Refuses empty images,
/// other depths and channel counts, with the reason.
GreyResult toGrey8(const cv::Mat& image, bool allow_16bit = true);

/// Reads an image file as 8-bit grey via toGrey8; reason names the file.
GreyResult readGrey8(const std::string& path, bool allow_16bit = true);

}  // namespace stewart::vision
