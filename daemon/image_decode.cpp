#include "daemon/image_decode.hpp"

#include "vision/image_header.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstring>

namespace stewart::daemon {

using bot_core::image_t;

int bytesPerPixel(int f) {
  switch (f) {
    case image_t::PIXEL_FORMAT_GRAY: return 1;
    case image_t::PIXEL_FORMAT_LE_GRAY16: return 2;
    case image_t::PIXEL_FORMAT_RGB:
    case image_t::PIXEL_FORMAT_BGR: return 3;
    default: return 0;
  }
}

std::string pixelFormatName(int f) {
  switch (f) {
    case image_t::PIXEL_FORMAT_GRAY: return "GRAY";
    case image_t::PIXEL_FORMAT_LE_GRAY16: return "LE_GRAY16";
    case image_t::PIXEL_FORMAT_RGB: return "RGB";
    case image_t::PIXEL_FORMAT_BGR: return "BGR";
    case image_t::PIXEL_FORMAT_MJPEG: return "MJPEG";
    case image_t::PIXEL_FORMAT_INVALID: return "INVALID";
    case image_t::PIXEL_FORMAT_ANY: return "ANY";
    default: return std::to_string(f);
  }
}

namespace {

ImageDecodeResult fail(Reason r, std::string detail) { return ImageDecodeResult{r, std::move(detail)}; }

bool isJpeg(const std::uint8_t* p, std::size_t n) { return n >= 3 && p[0] == 0xFF && p[1] == 0xD8 && p[2] == 0xFF; }
bool isPng(const std::uint8_t* p, std::size_t n) {
  static const std::uint8_t sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  return n >= 8 && std::memcmp(p, sig, 8) == 0;
}

/// libjpeg decodes a truncated stream with a warning only; the EOI marker
/// (possibly followed by padding) tells a complete one.
bool hasJpegEnd(const std::uint8_t* p, std::size_t n) {
  std::size_t end = n;
  while (end > 2 && n - end < 64 && p[end - 1] == 0) --end;  // zero padding of some drivers
  return end >= 2 && p[end - 2] == 0xFF && p[end - 1] == 0xD9;
}

}  // namespace

ImageDecodeResult decodeToGrey(const image_t& msg, int width, int height, cv::Mat& grey, ImageDecodeScratch& scratch) {
  if (msg.size < 0 || static_cast<std::size_t>(msg.size) != msg.data.size())
    return fail(Reason::ImageSizeMismatch, "size field " + std::to_string(msg.size) + " but " +
                                               std::to_string(msg.data.size()) + " data bytes");
  ImageView v;
  v.utime = msg.utime;
  v.width = msg.width;
  v.height = msg.height;
  v.row_stride = msg.row_stride;
  v.pixelformat = msg.pixelformat;
  v.size = msg.size;
  v.data = msg.data.data();
  v.nmetadata = msg.nmetadata;
  return decodeToGrey(v, width, height, grey, scratch);
}

ImageDecodeResult decodeToGrey(const ImageView& img, int width, int height, cv::Mat& grey, ImageDecodeScratch& scratch,
                               bool borrow) {
  if (img.size < 0 || (img.size > 0 && img.data == nullptr))
    return fail(Reason::ImageSizeMismatch, "size field " + std::to_string(img.size));
  if (img.width != width || img.height != height)
    return fail(Reason::ImageCalibrationMismatch, std::to_string(img.width) + "x" + std::to_string(img.height) +
                                                      " image, the cameras are calibrated for " + std::to_string(width) +
                                                      "x" + std::to_string(height));
  if (grey.rows != height || grey.cols != width || grey.type() != CV_8UC1)
    return fail(Reason::ImageCalibrationMismatch, "internal: destination buffer has the wrong size");
  const std::uint8_t* data = img.data;
  const auto n = static_cast<std::size_t>(img.size);

  if (img.pixelformat == image_t::PIXEL_FORMAT_MJPEG) {
    if (!isJpeg(data, n) && !isPng(data, n))
      return fail(Reason::ImageCorruptCompressed, "payload is neither JPEG (FF D8 FF) nor PNG (89 50 4E 47 …)");
    if (isJpeg(data, n) && !hasJpegEnd(data, n))
      return fail(Reason::ImageCorruptCompressed, "JPEG payload has no end-of-image marker (FF D9): truncated");
    // Decompression bombs: the header's size must be the calibrated one before anything is decoded
    // (a 0.8 MB PNG claiming 20000×20000 would otherwise allocate 2 × 400 MB on this thread).
    std::string why;
    const auto header = vision::readEncodedImageHeader(data, n, why);
    if (!header) return fail(Reason::ImageCorruptCompressed, why);
    if (header->width != width || header->height != height)
      return fail(Reason::ImageSizeMismatch, std::string(header->format == vision::EncodedImageHeader::Format::Png
                                                             ? "PNG"
                                                             : "JPEG") +
                                                 " header claims " + std::to_string(header->width) + "x" +
                                                 std::to_string(header->height) + "; not decoded (the message says " +
                                                 std::to_string(img.width) + "x" + std::to_string(img.height) + ")");
    const cv::Mat buf(1, static_cast<int>(n), CV_8UC1, const_cast<std::uint8_t*>(data));
    try {
      // No output placeholder: OpenCV 4.6 leaves a placeholder's old image in place when
      // decoding fails, which would pass a corrupt payload off as the previous frame.
      scratch.decoded = cv::imdecode(buf, cv::IMREAD_GRAYSCALE);
    } catch (const cv::Exception& e) {
      return fail(Reason::ImageCorruptCompressed, std::string("decoder: ") + e.what());
    }
    if (scratch.decoded.empty()) return fail(Reason::ImageCorruptCompressed, "JPEG/PNG payload does not decode");
    if (scratch.decoded.cols != width || scratch.decoded.rows != height)
      return fail(Reason::ImageSizeMismatch, "compressed payload decodes to " + std::to_string(scratch.decoded.cols) +
                                                 "x" + std::to_string(scratch.decoded.rows) + " but the message says " +
                                                 std::to_string(img.width) + "x" + std::to_string(img.height));
    scratch.decoded.copyTo(grey);
    return {};
  }

  const int bpp = bytesPerPixel(img.pixelformat);
  if (bpp == 0)
    return fail(Reason::ImageUnknownPixelFormat, "pixel format " + pixelFormatName(img.pixelformat) +
                                                     " (use GRAY, LE_GRAY16, RGB, BGR or MJPEG/PNG payloads)");
  const std::int64_t min_stride = static_cast<std::int64_t>(width) * bpp;
  if (img.row_stride < min_stride)
    return fail(Reason::ImageSizeMismatch, "row_stride " + std::to_string(img.row_stride) + " < width × " +
                                               std::to_string(bpp) + " = " + std::to_string(min_stride));
  if (static_cast<std::int64_t>(n) != static_cast<std::int64_t>(img.row_stride) * height)
    return fail(Reason::ImageSizeMismatch, "size " + std::to_string(n) + " ≠ row_stride × height = " +
                                               std::to_string(static_cast<std::int64_t>(img.row_stride) * height));
  auto* p = const_cast<std::uint8_t*>(data);
  const auto stride = static_cast<std::size_t>(img.row_stride);
  switch (img.pixelformat) {
    case image_t::PIXEL_FORMAT_GRAY:
      if (borrow) grey = cv::Mat(height, width, CV_8UC1, p, stride);
      else cv::Mat(height, width, CV_8UC1, p, stride).copyTo(grey);
      break;
    case image_t::PIXEL_FORMAT_LE_GRAY16:
      cv::Mat(height, width, CV_16UC1, p, stride).convertTo(grey, CV_8U, 1.0 / 256.0);
      break;
    case image_t::PIXEL_FORMAT_RGB: cv::cvtColor(cv::Mat(height, width, CV_8UC3, p, stride), grey, cv::COLOR_RGB2GRAY); break;
    case image_t::PIXEL_FORMAT_BGR: cv::cvtColor(cv::Mat(height, width, CV_8UC3, p, stride), grey, cv::COLOR_BGR2GRAY); break;
    default: break;
  }
  return {};
}

std::size_t stereoMessageBytes(int width, int height, int bpp) {
  // images_t: 8 (fingerprint) + 8 + 4 + 2×2 + per image 8+4·5+payload+4 (no metadata); plus LCM's channel header.
  const std::size_t per_image = 36 + static_cast<std::size_t>(width) * static_cast<std::size_t>(height) *
                                         static_cast<std::size_t>(bpp);
  return 24 + 2 * per_image;
}

}  // namespace stewart::daemon
