// stewart-sim's network safety: ttl=0 inside scripts/netns-run (or --allow-host-network); ttl > 0 only in a
// private network namespace without a default route and without interfaces other than loopback, veth, bridge.
#include "sim/net_safety.hpp"

#include <catch2/catch.hpp>

using stewart::sim::NetFacts;
using stewart::sim::networkRefusal;

namespace {
const std::string kTtl0 = "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304";
const std::string kTtl1 = "udpm://239.255.76.67:7667?ttl=1&recv_buf_size=4194304";

NetFacts testNamespace() {
  NetFacts f;
  f.netns_env = true;
  return f;
}
}  // namespace

TEST_CASE("network safety: ttl=0 needs scripts/netns-run or --allow-host-network, other providers are free") {
  NetFacts host;
  CHECK(networkRefusal(kTtl0, false, host).find("outside a private network namespace") != std::string::npos);
  CHECK(networkRefusal(kTtl0, true, host).empty());
  CHECK(networkRefusal(kTtl0, false, testNamespace()).empty());
  CHECK(networkRefusal("udpm://239.255.76.67:7667", false, testNamespace()).empty());  // no ttl: LCM's default 0
  CHECK(networkRefusal("memq://", false, host).empty());
  CHECK(networkRefusal("file:///tmp/x.lcm?mode=w", false, host).empty());
}

TEST_CASE("network safety: ttl > 0 only in a private namespace with no default route and virtual links only") {
  CHECK(networkRefusal(kTtl1, false, testNamespace()).empty());
  CHECK(networkRefusal(kTtl1, true, NetFacts{}).find("only inside a private network namespace") != std::string::npos);
  NetFacts env_only = testNamespace();
  env_only.host_netns = true;  // STEWART_IN_NETNS set by hand in the host's namespace
  CHECK_FALSE(networkRefusal(kTtl1, false, env_only).empty());
  NetFacts routed = testNamespace();
  routed.default_route = true;
  CHECK(networkRefusal(kTtl1, false, routed).find("default route") != std::string::npos);
  NetFacts nic = testNamespace();
  nic.other_interfaces = {"eth0 (virtio_net)"};
  CHECK(networkRefusal(kTtl1, false, nic).find("eth0 (virtio_net)") != std::string::npos);
}

TEST_CASE("network safety: the facts of this process's namespace are read") {
  NetFacts f = stewart::sim::readNetFacts();
  if (f.netns_env) {
    // scripts/netns-run: loopback only, no route off the machine.
    CHECK_FALSE(f.default_route);
    CHECK(f.other_interfaces.empty());
  } else {
    // ctest outside it: the machine's namespace; even with STEWART_IN_NETNS set by hand, its route or its
    // interface refuse ttl > 0.
    f.netns_env = true;
    INFO("host namespace: default route " << f.default_route << ", other interfaces " << f.other_interfaces.size());
    CHECK_FALSE(networkRefusal(kTtl1, false, f).empty());
  }
}
