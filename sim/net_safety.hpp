// Network safety of stewart-sim (DESIGN.md, "Network safety"): the simulator publishes udpm multicast only
// inside a private network namespace (scripts/netns-run), and with ttl > 0 — the multi-host test's links — only
// where nothing can carry it off the machine: not PID 1's network namespace (when that can be read), no default
// route (IPv4 or IPv6), and no interface but loopback, veth and bridge ones (asked by the driver's name,
// SIOCETHTOOL).
#pragma once

#include <string>
#include <vector>

namespace stewart::sim {

/// What the check looks at, read from the running process's network namespace.
struct NetFacts {
  bool netns_env = false;          ///< STEWART_IN_NETNS=1 (set by scripts/netns-run)
  bool host_netns = false;         ///< /proc/self/ns/net is /proc/1/ns/net (false when PID 1's cannot be read)
  bool default_route = false;      ///< an IPv4 or IPv6 default route exists
  std::vector<std::string> other_interfaces;  ///< "name (driver)" of every interface not loopback, veth or bridge
};

NetFacts readNetFacts();

/// "" when `url` may be used here; else why not and what to do. `allow_host`: --allow-host-network (ttl=0 only).
std::string networkRefusal(const std::string& url, bool allow_host, const NetFacts& facts);

}  // namespace stewart::sim
