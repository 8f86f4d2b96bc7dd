// A message of a daemon channel decoded into a reused message, or the reason it
// was refused (live and replay alike; lcmtypes/decode.hpp never throws).
#pragma once

#include "daemon/reasons.hpp"
#include "lcmtypes/decode.hpp"

#include <cstddef>

namespace stewart::daemon {

template <class Msg>
Reason decodeInto(Msg& msg, const void* data, std::size_t size, Reason bad_fingerprint, Reason malformed) {
  switch (lcmio::decodeMessage(msg, data, size)) {
    case lcmio::DecodeStatus::Ok: return Reason::None;
    case lcmio::DecodeStatus::BadFingerprint: return bad_fingerprint;
    case lcmio::DecodeStatus::Malformed: break;
  }
  return malformed;
}

}  // namespace stewart::daemon
