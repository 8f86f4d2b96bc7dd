#include "vision/grey_image.hpp"

#include "vision/image_header.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <fstream>
#include <vector>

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

namespace {

/// Why a PNG / JPEG file must not be decoded (its header claims too many pixels, or is broken), empty
/// otherwise or for other formats. Reads at most the first 1 MiB (a JPEG's SOFn follows its APPn segments).
std::string headerRefusal(const std::string& path) {
  constexpr std::size_t kPrefix = std::size_t{1} << 20;
  std::ifstream in(path, std::ios::binary);
  std::vector<std::uint8_t> head(kPrefix);
  in.read(reinterpret_cast<char*>(head.data()), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  const bool whole = head.size() < kPrefix;
  std::string why;
  const auto h = readEncodedImageHeader(head.data(), head.size(), why);
  if (h) return checkDecodedSize(*h);
  const bool png_or_jpeg = why.rfind("neither", 0) != 0;
  return png_or_jpeg && whole ? why : std::string{};  // a longer JPEG header: left to the decoder
}

}  // namespace

GreyResult readGrey8(const std::string& path, bool allow_16bit) {
  GreyResult r;
  if (std::string why = headerRefusal(path); !why.empty()) {
    r.reason = path + ": " + why;
    return r;
  }
  cv::Mat img;
  try {
    img = cv::imread(path, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {  // OpenCV's own limits (CV_IO_MAX_IMAGE_PIXELS) and decoder failures
    r.reason = path + ": cannot decode image: " + e.what();
    return r;
  }
  if (img.empty()) {
    r.reason = path + ": cannot read image (missing, unreadable or not an image format OpenCV decodes)";
    return r;
  }
  r = toGrey8(img, allow_16bit);
  if (!r.ok) r.reason = path + ": " + r.reason;
  return r;
}

}  // namespace stewart::vision
