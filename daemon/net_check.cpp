#include "daemon/net_check.hpp"

#include <algorithm>
#include <fstream>

namespace stewart::daemon {

LcmUrl parseLcmUrl(const std::string& url) {
  LcmUrl u;
  const auto sep = url.find("://");
  u.provider = sep == std::string::npos ? url : url.substr(0, sep);
  const auto q = url.find('?');
  if (q == std::string::npos) return u;
  std::size_t pos = q + 1;
  while (pos < url.size()) {
    const auto amp = url.find('&', pos);
    const std::string kv = url.substr(pos, amp == std::string::npos ? std::string::npos : amp - pos);
    const auto eq = kv.find('=');
    if (eq != std::string::npos) {
      const std::string k = kv.substr(0, eq), v = kv.substr(eq + 1);
      try {
        if (k == "recv_buf_size") u.recv_buf_size = std::stoll(v);
        if (k == "ttl") u.ttl = std::stoi(v);
      } catch (const std::exception&) {
        // left unset: reported as "not given" by the check
      }
    }
    if (amp == std::string::npos) break;
    pos = amp + 1;
  }
  return u;
}

std::optional<std::int64_t> readProcInt(const std::string& path) {
  std::ifstream in(path);
  std::int64_t v = 0;
  if (in >> v) return v;
  return std::nullopt;
}

BufferCheck checkReceiveBuffer(const std::string& url, std::int64_t largest, std::optional<std::int64_t> rmem_max,
                               std::optional<std::int64_t> rmem_default) {
  BufferCheck c;
  const LcmUrl u = parseLcmUrl(url);
  if (u.provider != "udpm") {
    c.applicable = false;
    return c;
  }
  // Ask for 25 % headroom over the largest message, rounded up to MiB.
  const std::int64_t MiB = 1 << 20;
  const std::int64_t want_effective = largest + largest / 4;
  const std::int64_t want_request = ((want_effective / 2 + MiB - 1) / MiB) * MiB;
  const std::int64_t request = u.recv_buf_size.value_or(rmem_default.value_or(212992));
  const std::int64_t capped = rmem_max ? std::min(request, *rmem_max) : request;
  c.effective_bytes = 2 * capped;
  const std::string sz = std::to_string(largest);
  if (!u.recv_buf_size && 2 * request < want_effective) {
    c.ok = false;
    c.messages.push_back("the LCM URL has no recv_buf_size, so the kernel default (" + std::to_string(request) +
                         " bytes) is used and " + sz + "-byte stereo messages will be lost: add recv_buf_size=" +
                         std::to_string(want_request) + " to --lcm-url / lcm_url");
  } else if (u.recv_buf_size && 2 * request < want_effective) {
    c.ok = false;
    c.messages.push_back("recv_buf_size=" + std::to_string(request) + " in the LCM URL is too small for " + sz +
                         "-byte stereo messages: set recv_buf_size=" + std::to_string(want_request));
  }
  if (rmem_max && *rmem_max < std::max(request, want_request) && 2 * *rmem_max < want_effective) {
    c.ok = false;
    c.messages.push_back("net.core.rmem_max=" + std::to_string(*rmem_max) + " caps the receive buffer at " +
                         std::to_string(2 * *rmem_max) + " bytes (after the kernel's doubling), too small for " + sz +
                         "-byte messages: run `sudo sysctl -w net.core.rmem_max=" + std::to_string(want_request) +
                         "` and persist it in /etc/sysctl.d/ (it cannot be raised inside a network namespace)");
  }
  if (largest > 8 * MiB)
    c.messages.push_back("stereo messages of " + sz + " bytes exceed ≈ 8 MB, which LCM mostly loses even with a 4 MiB "
                         "buffer: publish the cameras on two bot_core.image_t channels (input.mode: image_pair) or "
                         "send lossless PNG payloads");
  return c;
}

}  // namespace stewart::daemon
