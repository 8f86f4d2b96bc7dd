// Zero-copy views of bot_core.image_t / bot_core.images_t messages: the LCM
// encoding (big-endian, fingerprint first) parsed in place, so the receive
// thread copies each pixel once, straight into a preallocated frame, and never
// allocates (the generated decode() would copy the pixels into a std::vector
// first). Same checks as decode(): fingerprint and every length against the buffer.
#pragma once

#include "daemon/reasons.hpp"

#include <array>
#include <cstddef>
#include <cstdint>

namespace stewart::daemon {

struct ImageView {
  std::int64_t utime = 0;
  std::int32_t width = 0, height = 0, row_stride = 0, pixelformat = 0, size = 0;
  const std::uint8_t* data = nullptr;  ///< size bytes inside the message buffer
  std::int32_t nmetadata = 0;
};

inline constexpr int kMaxImagesPerMessage = 8;

struct ImagesView {
  std::int64_t utime = 0;
  std::int32_t n_images = 0;
  std::array<std::int16_t, kMaxImagesPerMessage> image_types{};
  std::array<ImageView, kMaxImagesPerMessage> images{};
};

/// Parses a whole bot_core.image_t message (with its fingerprint). Returns
/// Reason::None, ImageBadFingerprint or ImageTruncated (also for negative
/// lengths and trailing garbage).
Reason parseImageMessage(const void* buf, std::size_t n, ImageView& out);
/// Parses a whole bot_core.images_t message; more than kMaxImagesPerMessage
/// images is ImageMissingLeftRight (not a stereo pair).
Reason parseImagesMessage(const void* buf, std::size_t n, ImagesView& out);

}  // namespace stewart::daemon
