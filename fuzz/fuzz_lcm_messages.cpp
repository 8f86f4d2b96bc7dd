// LCM message decoding of the daemon's input channels (leg readings, commands) and of the kinematic
// parameters it publishes (a controller decodes them) through lcm-gen's
// decode, wrapped as the daemon wraps it (any exception is a counted refusal, [R1] defect 1), and
// the zero-copy image views the daemon parses images with. The first byte picks the type; the rest is
// the message. Not lcm-gen's images_t/image_t decode: the daemon never runs it on received bytes, and it
// allocates nmetadata × image_metadata_t before checking the buffer (finding F1 of scripts/fuzz, 77 GB
// from a 200-byte message; tests/daemon/test_image_view.cpp checks the view refuses that message).
// Property: no crash and no sanitizer finding (exceptions derived from std::exception are refusals).
#include "daemon/image_view.hpp"

#include <stewart/command_t.hpp>
#include <stewart/kinematic_params_t.hpp>
#include <stewart/leg_readings_t.hpp>
#include <stewart/pose_request_t.hpp>

#include <cstddef>
#include <cstdint>
#include <exception>

namespace {

template <class Msg>
void decode(const std::uint8_t* data, std::size_t size) {
  Msg msg;
  try {
    msg.decode(data, 0, static_cast<int>(size));
  } catch (const std::exception&) {
    // lcm-gen throws std::length_error for a string length field <= 0: a refusal, not a crash.
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::uint8_t* msg = data + 1;
  const std::size_t n = size - 1;
  switch (data[0] % 5) {
    case 0: decode<stewart::leg_readings_t>(msg, n); break;
    case 1: decode<stewart::command_t>(msg, n); break;
    case 2: decode<stewart::pose_request_t>(msg, n); break;  // stewart-sim's input channel
    case 4: decode<stewart::kinematic_params_t>(msg, n); break;  // what a controller reads of the daemon
    default: {
      stewart::daemon::ImagesView v;
      stewart::daemon::parseImagesMessage(msg, n, v);
      stewart::daemon::ImageView one;
      stewart::daemon::parseImageMessage(msg, n, one);
    }
  }
  return 0;
}
