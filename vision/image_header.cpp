#include "vision/image_header.hpp"

#include <cstring>

namespace stewart::vision {

namespace {

std::optional<EncodedImageHeader> refuse(std::string& why, std::string reason) {
  why = std::move(reason);
  return std::nullopt;
}

std::uint32_t be16(const std::uint8_t* p) { return (std::uint32_t{p[0]} << 8) | p[1]; }
std::uint32_t be32(const std::uint8_t* p) { return (be16(p) << 16) | be16(p + 2); }

std::optional<EncodedImageHeader> png(const std::uint8_t* d, std::size_t n, std::string& why) {
  // 8-byte signature, then the first chunk must be IHDR: length 13, "IHDR", width, height (big-endian).
  if (n < 24) return refuse(why, "PNG header truncated (" + std::to_string(n) + " bytes)");
  if (be32(d + 8) != 13 || std::memcmp(d + 12, "IHDR", 4) != 0)
    return refuse(why, "PNG without an IHDR chunk first");
  EncodedImageHeader h{EncodedImageHeader::Format::Png, be32(d + 16), be32(d + 20)};
  if (h.width == 0 || h.height == 0 || h.width > 0x7FFFFFFF || h.height > 0x7FFFFFFF)
    return refuse(why, "PNG IHDR gives an invalid size " + std::to_string(h.width) + "x" + std::to_string(h.height));
  return h;
}

bool isSof(std::uint8_t m) { return m >= 0xC0 && m <= 0xCF && m != 0xC4 && m != 0xC8 && m != 0xCC; }

std::optional<EncodedImageHeader> jpeg(const std::uint8_t* d, std::size_t n, std::string& why) {
  std::size_t i = 2;  // after SOI (FF D8)
  while (i + 1 < n) {
    if (d[i] != 0xFF) return refuse(why, "JPEG marker expected at byte " + std::to_string(i));
    const std::uint8_t m = d[i + 1];
    if (m == 0xFF) {  // fill byte
      ++i;
      continue;
    }
    i += 2;
    if (m == 0x01 || (m >= 0xD0 && m <= 0xD7)) continue;  // TEM, RSTn: no length
    if (m == 0xD9 || m == 0xDA) break;                     // EOI or start of scan before any SOFn
    if (i + 2 > n) break;
    const std::size_t len = be16(d + i);
    if (len < 2) return refuse(why, "JPEG segment length " + std::to_string(len) + " at byte " + std::to_string(i));
    if (isSof(m)) {
      // SOFn: length(2) precision(1) height(2) width(2).
      if (len < 7 || i + 7 > n) break;
      EncodedImageHeader h{EncodedImageHeader::Format::Jpeg, be16(d + i + 5), be16(d + i + 3)};
      if (h.width == 0 || h.height == 0)
        return refuse(why, "JPEG frame header gives size " + std::to_string(h.width) + "x" + std::to_string(h.height) +
                     " (height from a DNL marker is not supported)");
      return h;
    }
    i += len;
  }
  return refuse(why, "JPEG without a frame header (SOFn) before its scan or end");
}

}  // namespace

std::optional<EncodedImageHeader> readEncodedImageHeader(const std::uint8_t* d, std::size_t n, std::string& why) {
  static const std::uint8_t kPngSig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  if (d != nullptr && n >= 8 && std::memcmp(d, kPngSig, 8) == 0) return png(d, n, why);
  if (d != nullptr && n >= 3 && d[0] == 0xFF && d[1] == 0xD8 && d[2] == 0xFF) return jpeg(d, n, why);
  return refuse(why, "neither PNG (89 50 4E 47 …) nor JPEG (FF D8 FF)");
}

std::string checkDecodedSize(const EncodedImageHeader& h, std::int64_t max_pixels) {
  if (h.width * h.height <= max_pixels) return {};
  return std::string(h.format == EncodedImageHeader::Format::Png ? "PNG" : "JPEG") + " header claims " +
         std::to_string(h.width) + "x" + std::to_string(h.height) + " = " + std::to_string(h.width * h.height) +
         " pixels, more than the " + std::to_string(max_pixels) +
         " this tool decodes (a truncated or malicious file?); crop or scale the image";
}

}  // namespace stewart::vision
