// The LCM log reader of `stewart-calibd --replay` (daemon/replay.cpp reads with lcm::LogFile):
// the input is written to a file and read event by event to the end.
// Property: no crash and no sanitizer finding.
#include "fuzz_input.hpp"

#include <lcm/lcm-cpp.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const stewart::fuzz::TempFile f(data, size, ".lcm");
  lcm::LogFile in(f.path(), "r");
  if (!in.good()) return 0;
  std::size_t bytes = 0;
  while (const lcm::LogEvent* ev = in.readNextEvent()) {
    bytes += static_cast<std::size_t>(ev->datalen) + ev->channel.size();
    if (ev->datalen > 0 && ev->data == nullptr) std::abort();
  }
  return bytes == static_cast<std::size_t>(-1);  // keeps the loop's reads observable
}
