// Test support: a small, valid PNG whose IHDR claims another size (a decompression bomb's header:
// the data is the small image's, the CRC is right, so libpng starts decoding at the claimed size).
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cstdint>
#include <vector>

namespace stewart::test {

/// CRC-32 of PNG chunks (ISO 3309, polynomial 0xEDB88320).
inline std::uint32_t pngCrc(const std::uint8_t* p, std::size_t n) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < n; ++i) {
    c ^= p[i];
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return c ^ 0xFFFFFFFFu;
}

inline void putBe32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (24 - 8 * i));
}

/// A 16×16 grey PNG re-labelled width × height in its IHDR (with the matching CRC).
inline std::vector<std::uint8_t> pngClaiming(std::uint32_t width, std::uint32_t height) {
  std::vector<std::uint8_t> png;
  cv::imencode(".png", cv::Mat(16, 16, CV_8UC1, cv::Scalar(0)), png);
  putBe32(png.data() + 16, width);
  putBe32(png.data() + 20, height);
  putBe32(png.data() + 29, pngCrc(png.data() + 12, 17));  // CRC over "IHDR" + its 13 data bytes
  return png;
}

}  // namespace stewart::test
