// Decoding an lcm-gen message from bytes that came off the network or out of a log.
//
// lcm-gen's C++ decode trusts the length fields it reads: a string whose length
// field is <= 0 makes it call std::string::assign(p, len - 1), which throws
// std::length_error; a huge array length makes it allocate before it checks the
// remaining bytes. Every decode of untrusted bytes goes through decodeMessage(),
// which turns any of that into a value: the caller counts it and goes on.
#pragma once

#include <climits>
#include <cstddef>
#include <cstdint>
#include <exception>

namespace stewart::lcmio {

enum class DecodeStatus : std::int8_t {
  Ok = 0,
  BadFingerprint,  ///< the first 8 bytes are not this type's fingerprint (another type on the channel)
  Malformed,       ///< right type, but the bytes are truncated or a length field is impossible
};

/// The fingerprint (first 8 bytes, big-endian) of an LCM message; 0 when shorter.
inline std::int64_t messageFingerprint(const void* data, std::size_t size) {
  if (size < 8) return 0;
  const auto* p = static_cast<const std::uint8_t*>(data);
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v = (v << 8) | p[i];
  return static_cast<std::int64_t>(v);
}

/// Decodes `size` bytes into a reused message. Never throws: lcm-gen's exceptions
/// (std::length_error, std::bad_alloc) become Malformed, and so do trailing bytes. After a failure `msg`
/// holds partial contents and must not be used.
template <class Msg>
DecodeStatus decodeMessage(Msg& msg, const void* data, std::size_t size) noexcept {
  if (size < 8 || messageFingerprint(data, size) != Msg::getHash()) return DecodeStatus::BadFingerprint;
  if (size > static_cast<std::size_t>(INT_MAX)) return DecodeStatus::Malformed;
  try {
    // An LCM message is exactly as long as its fields: trailing bytes mean another layout
    // (e.g. a publisher with seven q values instead of six), not a message to trust.
    if (msg.decode(data, 0, static_cast<int>(size)) != static_cast<int>(size)) return DecodeStatus::Malformed;
  } catch (const std::exception&) {
    return DecodeStatus::Malformed;
  }
  return DecodeStatus::Ok;
}

}  // namespace stewart::lcmio
