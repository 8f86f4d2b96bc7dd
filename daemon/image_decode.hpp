// bot_core.image_t → 8-bit grey of the calibrated size, validated field by field.
// Raw GRAY / RGB / BGR / LE_GRAY16 are converted straight into the caller's
// preallocated buffer (no allocation); MJPEG-labelled payloads are decoded as
// JPEG or PNG (by their magic bytes) — that path allocates the decoded image per
// frame (cv::imdecode), the one exception to the no-allocation rule.
#pragma once

#include "daemon/image_view.hpp"
#include "daemon/reasons.hpp"

#include <bot_core/image_t.hpp>
#include <opencv2/core.hpp>

#include <cstddef>
#include <string>

namespace stewart::daemon {

struct ImageDecodeResult {
  Reason reason = Reason::None;  ///< None on success
  std::string detail;            ///< for the log: which field, which values
  bool ok() const { return reason == Reason::None; }
};

/// Reusable buffers of one decoding thread.
struct ImageDecodeScratch {
  cv::Mat decoded;  ///< output of cv::imdecode
};

/// Bytes per pixel of a raw pixel format, 0 for compressed / unsupported ones.
int bytesPerPixel(int pixelformat);
/// Printable name ("GRAY", "MJPEG", …) or the number.
std::string pixelFormatName(int pixelformat);

/// Validates `img` against the calibrated size (width × height) and converts it
/// to `grey` (CV_8UC1, already allocated at that size; its data is reused).
/// `borrow` (replay, whose message bytes outlive the pair): an 8-bit GRAY image is not
/// copied — `grey` becomes a header into img.data; the caller points `grey` at its own
/// buffer again before the next decode.
ImageDecodeResult decodeToGrey(const ImageView& img, int width, int height, cv::Mat& grey,
                               ImageDecodeScratch& scratch, bool borrow = false);
/// The same for a decoded message (tests, tools).
ImageDecodeResult decodeToGrey(const bot_core::image_t& img, int width, int height, cv::Mat& grey,
                               ImageDecodeScratch& scratch);

/// Encoded size in bytes of a bot_core.images_t pair of raw images (for the
/// receive-buffer check).
std::size_t stereoMessageBytes(int width, int height, int bytes_per_pixel);

}  // namespace stewart::daemon
