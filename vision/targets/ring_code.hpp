// The ring code of circular coded photogrammetric targets (close-range
// photogrammetry; scheme of the expired patent DE19733466A1, and the
// CCTDecode variant). Pure arithmetic on N-bit codes: no images here.
//
// Geometry (units of the centre dot's radius r): dot of radius r, code ring
// from 2r to 3r split into N equal segments; segment k spans the angles
// [k, k+1)·360°/N measured from the image x-axis toward the image y-axis
// (clockwise on screen, y down).
//  - Schneider: segment k carries bit N−1−k (reading clockwise gives the bits
//    most significant first). Valid codes c: c is its own smallest cyclic
//    rotation, 0 < c < 2^N−1, popcount(c) even, and bits k and k+N/2 are both
//    1 for some k < N/2. ID = 1-based rank of c among the valid codes.
//  - CCTDecode: segment k carries bit k (least significant first); any code
//    that is its own smallest rotation other than 0 and 2^N−1; ID = code.
#pragma once

#include "vision/target_detection.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace stewart::vision::targets {

enum class RingScheme : std::uint8_t { Schneider = 0, CctDecode = 1 };

/// "schneider" / "cctdecode".
const char* toString(RingScheme s);
/// Parses "schneider" / "cctdecode"; nullopt otherwise.
std::optional<RingScheme> parseRingScheme(const std::string& s);
/// The TargetFamily a scheme's detections carry.
TargetFamily familyOf(RingScheme s);

/// Light: light target on a dark ground (retro-reflective); Dark: printed dark on light.
enum class Polarity : std::uint8_t { Auto = 0, Light = 1, Dark = 2 };
const char* toString(Polarity p);
std::optional<Polarity> parsePolarity(const std::string& s);  ///< "auto" / "light" / "dark"

/// N = 8, 10, 12, 14, 16.
bool isSupportedBits(int bits);

/// Smallest value among the N cyclic rotations of an N-bit word.
std::uint32_t smallestRotation(std::uint32_t word, int bits);

/// Whether `code` is valid in the scheme (see the header comment).
bool isValidCode(std::uint32_t code, int bits, RingScheme scheme);

/// The codebook of one (N, scheme): valid codes in ascending order.
class RingCodebook {
 public:
  /// Precondition: isSupportedBits(bits).
  RingCodebook(int bits, RingScheme scheme);

  int bits() const { return bits_; }
  RingScheme scheme() const { return scheme_; }
  /// Number of IDs (Schneider: number of valid codes).
  int size() const { return static_cast<int>(codes_.size()); }
  /// All valid codes, ascending.
  const std::vector<std::uint32_t>& codes() const { return codes_; }

  /// ID of a valid code; nullopt when the code is not valid.
  std::optional<int> idOf(std::uint32_t code) const;
  /// Code of an ID; nullopt when the ID does not exist.
  std::optional<std::uint32_t> codeOf(int id) const;
  /// All IDs in ascending order.
  std::vector<int> ids() const;

  /// Segment fill pattern of a code: bit k of the result = segment k filled.
  std::uint32_t segmentsOf(std::uint32_t code) const;
  /// The word read from a segment pattern (before taking the smallest rotation).
  std::uint32_t wordOf(std::uint32_t segments) const;

 private:
  int bits_;
  RingScheme scheme_;
  std::vector<std::uint32_t> codes_;
};

}  // namespace stewart::vision::targets
