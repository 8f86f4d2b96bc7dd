// The pixel dimensions a PNG or JPEG byte stream claims in its header (PNG IHDR, JPEG SOFn), read
// before decoding so that a small file claiming a huge image (a decompression bomb) is refused
// with a reason instead of being decoded (the daemon's MJPEG/PNG payloads, `stewart targets detect`).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

namespace stewart::vision {

struct EncodedImageHeader {
  enum class Format { Png, Jpeg };
  Format format = Format::Png;
  std::int64_t width = 0;
  std::int64_t height = 0;
};

/// The header of a PNG (signature + IHDR) or JPEG (SOI … SOFn) stream. nullopt with `why` set when
/// the bytes are neither, or the header is truncated / gives no size (JPEG height 0 = DNL, refused).
std::optional<EncodedImageHeader> readEncodedImageHeader(const std::uint8_t* data, std::size_t n, std::string& why);

/// Largest image the tools decode: 2^28 pixels (e.g. 16384 × 16384, 256 MiB as 8-bit grey).
inline constexpr std::int64_t kMaxDecodedPixels = std::int64_t{1} << 28;

/// Empty when `h` may be decoded under `max_pixels`, else why not (the claimed size and the limit).
std::string checkDecodedSize(const EncodedImageHeader& h, std::int64_t max_pixels = kMaxDecodedPixels);

}  // namespace stewart::vision
