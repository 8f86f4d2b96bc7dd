#include "vision/grey_image.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace stewart::vision {

GreyResult toGrey8(const cv::Mat& image, bool allow_16bit) {
  GreyResult r;
  if (image.empty()) {
    r.reason = "image is empty";
    return r;
  }
  const int depth = image.depth(), ch = image.channels();
  if (depth == CV_8U && ch == 1) {
    r.grey = image;
  } else if (depth == CV_8U && (ch == 3 || ch == 4)) {
    cv::cvtColor(image, r.grey, ch == 3 ? cv::COLOR_BGR2GRAY : cv::COLOR_BGRA2GRAY);
    r.converted = true;
  } else if (depth == CV_16U && ch == 1) {
    if (!allow_16bit) {
      r.reason = "16-bit image refused (allow 16-bit input or convert it to 8 bits first)";
      return r;
    }
    image.convertTo(r.grey, CV_8U, 1.0 / 256.0);
    r.converted = true;
  } else {
    r.reason = "unsupported image type (depth " + std::to_string(depth) + ", " + std::to_string(ch) +
               " channels): expected 8-bit grey, 8-bit BGR/BGRA or 16-bit grey";
    return r;
  }
  r.ok = true;
  return r;
}

GreyResult readGrey8(const std::string& path, bool allow_16bit) {
  const cv::Mat img = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (img.empty()) {
    GreyResult r;
    r.reason = path + ": cannot read image (missing, unreadable or not an image format OpenCV decodes)";
    return r;
  }
  GreyResult r = toGrey8(img, allow_16bit);
  if (!r.ok) r.reason = path + ": " + r.reason;
  return r;
}

}  // namespace stewart::vision
