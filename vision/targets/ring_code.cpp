#include "vision/targets/ring_code.hpp"

#include <algorithm>
#include <bitset>

namespace stewart::vision::targets {

const char* toString(RingScheme s) { return s == RingScheme::Schneider ? "schneider" : "cctdecode"; }

std::optional<RingScheme> parseRingScheme(const std::string& s) {
  if (s == "schneider") return RingScheme::Schneider;
  if (s == "cctdecode") return RingScheme::CctDecode;
  return std::nullopt;
}

TargetFamily familyOf(RingScheme s) {
  return s == RingScheme::Schneider ? TargetFamily::RingCodeSchneider : TargetFamily::RingCodeCctDecode;
}

const char* toString(Polarity p) {
  switch (p) {
    case Polarity::Auto: return "auto";
    case Polarity::Light: return "light";
    case Polarity::Dark: return "dark";
  }
  return "?";
}

std::optional<Polarity> parsePolarity(const std::string& s) {
  if (s == "auto") return Polarity::Auto;
  if (s == "light") return Polarity::Light;
  if (s == "dark") return Polarity::Dark;
  return std::nullopt;
}

bool isSupportedBits(int bits) { return bits >= 8 && bits <= 16 && bits % 2 == 0; }

std::uint32_t smallestRotation(std::uint32_t word, int bits) {
  const std::uint32_t mask = (1u << bits) - 1u;
  word &= mask;
  std::uint32_t best = word;
  for (int k = 1; k < bits; ++k) {
    word = ((word << 1) | (word >> (bits - 1))) & mask;
    best = std::min(best, word);
  }
  return best;
}

bool isValidCode(std::uint32_t code, int bits, RingScheme scheme) {
  if (!isSupportedBits(bits)) return false;
  const std::uint32_t all = (1u << bits) - 1u;
  if (code == 0 || code >= all) return false;
  if (smallestRotation(code, bits) != code) return false;
  if (scheme == RingScheme::CctDecode) return true;
  if (std::bitset<32>(code).count() % 2 != 0) return false;
  const int half = bits / 2;
  for (int k = 0; k < half; ++k)
    if (((code >> k) & 1u) && ((code >> (k + half)) & 1u)) return true;
  return false;
}

RingCodebook::RingCodebook(int bits, RingScheme scheme) : bits_(bits), scheme_(scheme) {
  if (!isSupportedBits(bits)) return;
  const std::uint32_t all = (1u << bits) - 1u;
  for (std::uint32_t c = 1; c < all; ++c)
    if (isValidCode(c, bits, scheme)) codes_.push_back(c);
}

std::optional<int> RingCodebook::idOf(std::uint32_t code) const {
  const auto it = std::lower_bound(codes_.begin(), codes_.end(), code);
  if (it == codes_.end() || *it != code) return std::nullopt;
  if (scheme_ == RingScheme::CctDecode) return static_cast<int>(code);
  return static_cast<int>(it - codes_.begin()) + 1;
}

std::optional<std::uint32_t> RingCodebook::codeOf(int id) const {
  if (scheme_ == RingScheme::CctDecode) {
    if (id <= 0 || !isValidCode(static_cast<std::uint32_t>(id), bits_, scheme_)) return std::nullopt;
    return static_cast<std::uint32_t>(id);
  }
  if (id < 1 || id > size()) return std::nullopt;
  return codes_[static_cast<std::size_t>(id - 1)];
}

std::vector<int> RingCodebook::ids() const {
  std::vector<int> out;
  out.reserve(codes_.size());
  for (const std::uint32_t c : codes_) out.push_back(*idOf(c));
  return out;
}

std::uint32_t RingCodebook::segmentsOf(std::uint32_t code) const {
  if (scheme_ == RingScheme::CctDecode) return code;  // segment k carries bit k
  std::uint32_t seg = 0;                              // segment k carries bit N−1−k
  for (int k = 0; k < bits_; ++k)
    if ((code >> (bits_ - 1 - k)) & 1u) seg |= 1u << k;
  return seg;
}

std::uint32_t RingCodebook::wordOf(std::uint32_t segments) const {
  return segmentsOf(segments);  // the mapping is its own inverse in both schemes
}

}  // namespace stewart::vision::targets
