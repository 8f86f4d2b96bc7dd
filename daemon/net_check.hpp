// The large-message rule (daemon/README.md, "Rig setup"): Linux delivers a UDP
// multicast fragment train only when the socket's receive buffer holds the whole
// message. The buffer LCM asks for is the URL's recv_buf_size (else the kernel
// default net.core.rmem_default); the kernel caps the request at
// net.core.rmem_max and then doubles it (bookkeeping). Measured on this machine
// (issue [D1]): 3–8 MB images are all lost with the default ≈ 208 KiB, 6.3 MB
// pairs at 40 Hz all arrive with recv_buf_size=4194304 (8 MiB effective), 10 MB
// messages mostly do not.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace stewart::daemon {

struct LcmUrl {
  std::string provider;  ///< "udpm", "memq", "file", …
  std::optional<std::int64_t> recv_buf_size;
  std::optional<int> ttl;
};

LcmUrl parseLcmUrl(const std::string& url);

/// Reads an integer from /proc/sys/… ; nullopt when unreadable.
std::optional<std::int64_t> readProcInt(const std::string& path);

struct BufferCheck {
  bool ok = true;                 ///< false: large messages will be lost
  bool applicable = true;         ///< false for non-udpm providers
  std::int64_t effective_bytes = 0;  ///< 2 × min(request, rmem_max)
  std::vector<std::string> messages;  ///< what is wrong and what to set
};

/// Compares what the URL asks for and what the kernel allows with the largest
/// message the cameras will send (`largest_bytes`).
BufferCheck checkReceiveBuffer(const std::string& url, std::int64_t largest_bytes,
                               std::optional<std::int64_t> rmem_max, std::optional<std::int64_t> rmem_default);

}  // namespace stewart::daemon
