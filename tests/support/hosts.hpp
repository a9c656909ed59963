// Hosts for the tests that need several: network namespaces, each joined by
// a veth pair to a bridge in a hub namespace, on the private addresses
// 10.77.0.1-4/24 (config/dds/multi-host.xml's peers), all made by the test
// and removed with it; impaired links with tc netem. Needs root
// (CAP_NET_ADMIN, and CAP_SYS_ADMIN for `ip netns exec`'s mounts) and
// iproute2; where any of it cannot work (not root, no ip, a container
// without the rights, a chroot whose root is no mount point) ok() is false
// and why_not() says which step failed and how, which the constructor also
// prints to stderr, so that a skipped test's output names the cause.
#pragma once

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace rotorguard::testing {

inline int sh(const std::string& command) { return std::system((command + " >/dev/null 2>&1").c_str()); }

// Runs `command` in /bin/sh: "" if it succeeded, else the command and what it
// printed (its first lines).
inline std::string sh_or_why(const std::string& command) {
  std::string out;
  FILE* p = ::popen((command + " 2>&1").c_str(), "r");
  if (!p) return "`" + command + "`: cannot start /bin/sh";
  char buf[256];
  while (std::fgets(buf, sizeof buf, p))
    if (out.size() < 300) out += buf;
  const int status = ::pclose(p);
  if (status == 0) return "";
  while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
  for (char& c : out)
    if (c == '\n') c = ';';
  return "`" + command + "` failed" + (out.empty() ? std::string() : ": " + out);
}

// Four hosts on one bridge; every namespace (and so every link) goes with it.
class Hosts {
 public:
  Hosts() : prefix_("rg" + std::to_string(::getpid() % 100000)) {
    why_not_ = make();
    if (!why_not_.empty()) {
      std::fprintf(stderr, "network namespaces unavailable here: %s\n", why_not_.c_str());
      std::fflush(stderr);
    }
  }
  ~Hosts() {
    for (const auto& n : made_) sh("ip netns del " + n);
  }
  bool ok() const { return why_not_.empty(); }
  // Why the hosts could not be made ("" when ok()).
  const std::string& why_not() const { return why_not_; }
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
  // The namespaces, the bridge and the links; "" or the first step that failed.
  std::string make() {
    if (::geteuid() != 0) return "needs root (CAP_NET_ADMIN and CAP_SYS_ADMIN)";
    if (::access("/usr/sbin/ip", X_OK) != 0) return "no /usr/sbin/ip (apt-get install iproute2)";
    const auto add_ns = [&](const std::string& name) {
      std::string why = sh_or_why("ip netns add " + name);
      if (why.empty()) made_.push_back(name);
      return why;
    };
    std::string why = add_ns(ns("hub"));
    for (const std::string& c : {"ip -n " + ns("hub") + " link add br0 type bridge", "ip -n " + ns("hub") + " link set br0 up"})
      if (why.empty()) why = sh_or_why(c);
    for (int i = 1; why.empty() && i <= 4; ++i) {
      const std::string host = ns("h" + std::to_string(i)), end = prefix_ + "v" + std::to_string(i),
                        port = prefix_ + "b" + std::to_string(i);
      why = add_ns(host);
      for (const std::string& c :
           {"ip link add " + end + " netns " + host + " type veth peer name " + port + " netns " + ns("hub"),
            "ip -n " + ns("hub") + " link set " + port + " master br0 up",
            "ip -n " + host + " addr add " + address(i) + "/24 dev " + end, "ip -n " + host + " link set " + end + " up",
            "ip -n " + host + " link set lo up"})
        if (why.empty()) why = sh_or_why(c);
    }
    // The services run through `ip netns exec` (on()), which also makes
    // mounts (a mount namespace of its own, a sysfs for the namespace): tried
    // here, so that a test skips instead of failing on services that never
    // start.
    if (why.empty()) why = sh_or_why("/usr/sbin/ip netns exec " + host(1) + " /bin/true");
    if (why.find("make-rslave") != std::string::npos) {
      why += " (in a chroot: make its root a mount point first, mount --bind ROOT ROOT)";
    }
    return why;
  }

  std::string ns(const std::string& name) const { return prefix_ + name; }
  std::string prefix_;
  std::string why_not_;
  std::vector<std::string> made_;
};

}  // namespace rotorguard::testing
