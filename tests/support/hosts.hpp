// Hosts for the tests that need several: network namespaces, each joined by
// a veth pair to a bridge in a hub namespace, on the private addresses
// 10.77.0.1-4/24 (config/dds/multi-host.xml's peers), all made by the test
// and removed with it; impaired links with tc netem. Needs root
// (CAP_NET_ADMIN) and iproute2; ok() is false without them.
#pragma once

#include <unistd.h>

#include <cstdlib>
#include <string>
#include <vector>

namespace rotorguard::testing {

inline int sh(const std::string& command) { return std::system((command + " >/dev/null 2>&1").c_str()); }

// Four hosts on one bridge; every namespace (and so every link) goes with it.
class Hosts {
 public:
  Hosts() : prefix_("rg" + std::to_string(::getpid() % 100000)) {
    ok_ = ::geteuid() == 0 && sh("ip netns add " + ns("hub")) == 0;
    if (!ok_) return;
    made_.push_back(ns("hub"));
    ok_ = sh("ip -n " + ns("hub") + " link add br0 type bridge") == 0 &&
          sh("ip -n " + ns("hub") + " link set br0 up") == 0;
    for (int i = 1; ok_ && i <= 4; ++i) {
      const std::string host = ns("h" + std::to_string(i)), end = prefix_ + "v" + std::to_string(i),
                        port = prefix_ + "b" + std::to_string(i);
      ok_ = sh("ip netns add " + host) == 0;
      if (ok_) made_.push_back(host);
      ok_ = ok_ && sh("ip link add " + end + " netns " + host + " type veth peer name " + port + " netns " + ns("hub")) == 0 &&
            sh("ip -n " + ns("hub") + " link set " + port + " master br0 up") == 0 &&
            sh("ip -n " + host + " addr add " + address(i) + "/24 dev " + end) == 0 &&
            sh("ip -n " + host + " link set " + end + " up") == 0 && sh("ip -n " + host + " link set lo up") == 0;
    }
  }
  ~Hosts() {
    for (const auto& n : made_) sh("ip netns del " + n);
  }
  bool ok() const { return ok_; }
  // tc netem on host i's link, both ways (its end and the bridge's port):
  // e.g. "delay 20ms 20ms loss 10%". False if tc refused it (a kernel
  // without sch_netem).
  bool netem(int i, const std::string& spec) const {
    const std::string end = prefix_ + "v" + std::to_string(i), port = prefix_ + "b" + std::to_string(i);
    return sh("ip netns exec " + host(i) + " tc qdisc add dev " + end + " root netem " + spec) == 0 &&
           sh("ip netns exec " + ns("hub") + " tc qdisc add dev " + port + " root netem " + spec) == 0;
  }
  // One UDP packet in `every` dropped at random, both ways, with nftables in
  // host i (kernels without netem have it). False if nft refused it.
  bool drop_udp(int i, int every) const {
    const std::string in = "ip netns exec " + host(i) + " nft ";
    // On the link only: the host's own loopback traffic is not the network's.
    const std::string rule = " meta l4proto udp numgen random mod " + std::to_string(every) + " == 0 drop";
    return sh(in + "add table inet rgloss") == 0 &&
           sh(in + "'add chain inet rgloss out { type filter hook output priority 0; policy accept; }'") == 0 &&
           sh(in + "'add chain inet rgloss in { type filter hook input priority 0; policy accept; }'") == 0 &&
           sh(in + "'add rule inet rgloss out oifname != \"lo\"" + rule + "'") == 0 &&
           sh(in + "'add rule inet rgloss in iifname != \"lo\"" + rule + "'") == 0;
  }
  std::string host(int i) const { return ns("h" + std::to_string(i)); }
  static std::string address(int i) { return "10.77.0." + std::to_string(i); }

  // argv run inside host i.
  std::vector<std::string> on(int i, std::vector<std::string> argv) const {
    argv.insert(argv.begin(), {"ip", "netns", "exec", host(i)});
    argv[0] = "/usr/sbin/ip";
    return argv;
  }

 private:
  std::string ns(const std::string& name) const { return prefix_ + name; }
  std::string prefix_;
  bool ok_ = false;
  std::vector<std::string> made_;
};

}  // namespace rotorguard::testing
