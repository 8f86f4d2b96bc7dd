// FNV-1a, 64 bit: a stable fingerprint of a text (a schedule in the journal header, the detector
// settings in stewart.stereo_detections_t), as 16 hex digits.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

namespace stewart {

inline constexpr std::uint64_t kFnv1a64Basis = 14695981039346656037ull;  ///< FNV-1a's offset basis

inline std::string fnv1a64Hex(std::string_view text, std::uint64_t basis = kFnv1a64Basis) {
  std::uint64_t h = basis;
  for (const unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char buf[24];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace stewart
