// daemon/net_check: the large-message rule of issue [D1].
#include "daemon/image_decode.hpp"
#include "daemon/net_check.hpp"

#include <catch2/catch.hpp>

using namespace stewart::daemon;

namespace {
const std::int64_t kPair = static_cast<std::int64_t>(stereoMessageBytes(2048, 1536, 1));  // ≈ 6.3 MB
const std::int64_t kMiB4 = 4194304;
bool mentions(const BufferCheck& c, const std::string& s) {
  for (const auto& m : c.messages)
    if (m.find(s) != std::string::npos) return true;
  return false;
}
}  // namespace

TEST_CASE("URL options are parsed", "[daemon][net]") {
  const LcmUrl u = parseLcmUrl("udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304");
  CHECK(u.provider == "udpm");
  CHECK(u.recv_buf_size == kMiB4);
  CHECK(u.ttl == 0);
  CHECK(parseLcmUrl("memq://").provider == "memq");
  CHECK_FALSE(parseLcmUrl("udpm://239.255.76.67:7667").recv_buf_size.has_value());
}

TEST_CASE("4 MiB receive buffer with rmem_max 4 MiB carries 6.3 MB pairs", "[daemon][net]") {
  const BufferCheck c = checkReceiveBuffer("udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304", kPair, kMiB4, 212992);
  CHECK(c.ok);
  CHECK(c.effective_bytes == 2 * kMiB4);
  CHECK(c.messages.empty());
}

TEST_CASE("the kernel default buffer is reported with the URL option to set", "[daemon][net]") {
  const BufferCheck c = checkReceiveBuffer("udpm://239.255.76.67:7667?ttl=0", kPair, kMiB4, 212992);
  CHECK_FALSE(c.ok);
  CHECK(mentions(c, "add recv_buf_size=4194304"));
}

TEST_CASE("a small recv_buf_size and a small rmem_max are both reported", "[daemon][net]") {
  const BufferCheck c = checkReceiveBuffer("udpm://239.255.76.67:7667?recv_buf_size=1048576", kPair, 1048576, 212992);
  CHECK_FALSE(c.ok);
  CHECK(mentions(c, "set recv_buf_size=4194304"));
  CHECK(mentions(c, "sysctl -w net.core.rmem_max=4194304"));
}

TEST_CASE("10 MB messages are advised onto per-camera channels and memq is exempt", "[daemon][net]") {
  const std::int64_t big = static_cast<std::int64_t>(stereoMessageBytes(2448, 2048, 1));  // two 5 MP images
  const BufferCheck c = checkReceiveBuffer("udpm://239.255.76.67:7667?recv_buf_size=4194304", big, kMiB4, 212992);
  CHECK_FALSE(c.ok);
  CHECK(mentions(c, "image_pair"));
  CHECK_FALSE(checkReceiveBuffer("memq://", big, kMiB4, 212992).applicable);
}
