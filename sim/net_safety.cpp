#include "sim/net_safety.hpp"

#include <linux/ethtool.h>
#include <linux/sockios.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

namespace stewart::sim {

namespace {

std::string link(const char* path) {
  char buf[256];
  const ssize_t n = readlink(path, buf, sizeof buf - 1);
  return n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string();
}

bool hasDefaultRoute() {
  std::ifstream v4("/proc/self/net/route");
  std::string line;
  std::getline(v4, line);  // header
  while (std::getline(v4, line)) {
    std::istringstream in(line);
    std::string iface, dest, gw, flags, refcnt, use, metric, mask;
    if (in >> iface >> dest >> gw >> flags >> refcnt >> use >> metric >> mask && dest == "00000000" && mask == "00000000")
      return true;
  }
  std::ifstream v6("/proc/self/net/ipv6_route");
  while (std::getline(v6, line)) {
    std::istringstream in(line);
    std::string dest, plen, src, slen, next, metric, ref, use, flags, iface;
    if (in >> dest >> plen >> src >> slen >> next >> metric >> ref >> use >> flags >> iface &&
        dest == std::string(32, '0') && plen == "00" && iface != "lo")
      return true;
  }
  return false;
}

/// Interfaces that could carry a packet off the machine: neither loopback nor veth / bridge.
std::vector<std::string> otherInterfaces() {
  std::vector<std::string> out;
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) return {"(no socket to ask the interfaces)"};
  struct if_nameindex* list = if_nameindex();
  for (struct if_nameindex* i = list; i && i->if_index != 0; ++i) {
    ifreq req{};
    std::strncpy(req.ifr_name, i->if_name, IFNAMSIZ - 1);
    if (ioctl(fd, SIOCGIFFLAGS, &req) == 0 && (req.ifr_flags & IFF_LOOPBACK)) continue;
    ethtool_drvinfo info{};
    info.cmd = ETHTOOL_GDRVINFO;
    req.ifr_data = reinterpret_cast<char*>(&info);
    const std::string driver = ioctl(fd, SIOCETHTOOL, &req) == 0 ? info.driver : "unknown";
    if (driver == "veth" || driver == "bridge") continue;
    out.push_back(std::string(i->if_name) + " (" + driver + ")");
  }
  if (list) if_freenameindex(list);
  close(fd);
  return out;
}

int ttlOf(const std::string& url) {
  const auto k = url.find("ttl=");
  return k == std::string::npos ? 0 : std::atoi(url.c_str() + k + 4);
}

}  // namespace

NetFacts readNetFacts() {
  NetFacts f;
  const char* ns = std::getenv("STEWART_IN_NETNS");
  f.netns_env = ns && std::string(ns) == "1";
  const std::string self = link("/proc/self/ns/net"), init = link("/proc/1/ns/net");
  f.host_netns = !self.empty() && self == init;
  f.default_route = hasDefaultRoute();
  f.other_interfaces = otherInterfaces();
  return f;
}

std::string networkRefusal(const std::string& url, bool allow_host, const NetFacts& f) {
  if (url.rfind("udpm", 0) != 0) return "";
  const int ttl = ttlOf(url);
  if (ttl == 0) {
    if (allow_host || f.netns_env) return "";
    return "refusing udpm outside a private network namespace — run inside scripts/netns-run, use --log OUT.lcm "
           "or a memq:// URL (or pass --allow-host-network on a rig whose multicast stays on loopback)";
  }
  const std::string no = "refusing udpm with ttl=" + std::to_string(ttl) + " ('" + url + "'): ";
  if (!f.netns_env || f.host_netns)
    return no + "ttl > 0 only inside a private network namespace of a test (scripts/netns-run; "
                "tests/integration/multihost_netns.py) — use ttl=0";
  if (f.default_route) return no + "this network namespace has a default route: the messages could leave the machine";
  if (!f.other_interfaces.empty()) {
    std::string names;
    for (const auto& i : f.other_interfaces) names += (names.empty() ? "" : ", ") + i;
    return no + "this network namespace has interfaces other than loopback, veth and bridge: " + names;
  }
  return "";
}

}  // namespace stewart::sim
