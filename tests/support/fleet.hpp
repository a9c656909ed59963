// The process fleet of an integration test: the real services on one DDS
// domain, each with its log in the test's directory, started in the order
// asked (the plant, which waits for its peers, usually last) and never left
// running. A test names what it starts and what it expects of each:
//
//   Fleet f(dir, 41);
//   Child& echo = f.echo("state", "state.jsonl");
//   Child& controller = f.controller(c);
//   Child& plant = f.plant(p, {"--wait-state-readers", "1"});
//   ASSERT_EQ(plant.wait(240s).code, 0) << plant.log();
// and whatever is still running when the fleet goes is stopped, the last
// started first. Members can run through a wrapper (a host's network
// namespace, a small /dev/shm of their own):
//
//   f.via([&](auto argv) { return hosts.on(2, argv); }).controller(c);
#pragma once

#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "process.hpp"

namespace rotorguard::testing {

class Fleet {
 public:
  // `env`: "KEY=value" for every process of the fleet (a UDP-only profile, a
  // topic prefix). `domain` < 0: no --domain (the environment's
  // ROTORGUARD_DOMAIN_ID, or the default).
  Fleet(const TempDir& dir, int domain, std::vector<std::string> env = {})
      : dir_(dir), domain_(domain < 0 ? "" : std::to_string(domain)), env_(std::move(env)) {}
  Fleet(const Fleet&) = delete;
  Fleet& operator=(const Fleet&) = delete;
  ~Fleet() {
    // The last started goes first (the plant before its peers).
    while (!members_.empty()) members_.pop_back();
  }

  // The members started from now on run as wrap(argv); an empty wrap: as
  // they are.
  using Wrap = std::function<std::vector<std::string>(std::vector<std::string>)>;
  Fleet& via(Wrap wrap) {
    wrap_ = std::move(wrap);
    return *this;
  }

  // bin/NAME ARGS... --domain D, its output in DIR/LABEL.log (LABEL: NAME
  // without "rotorguard-", then -2, -3 for another of the same).
  Child& start(const std::string& name, std::vector<std::string> args, std::string label = {}) {
    if (label.empty()) label = unique(name.rfind("rotorguard-", 0) == 0 ? name.substr(11) : name);
    std::vector<std::string> argv{bin(name)};
    argv.insert(argv.end(), args.begin(), args.end());
    if (!domain_.empty()) argv.insert(argv.end(), {"--domain", domain_});
    if (wrap_) argv = wrap_(std::move(argv));
    members_.push_back({label, std::make_unique<Child>(argv, dir_.path(label + ".log"), env_)});
    return *members_.back().child;
  }

  Child& controller(const std::string& config, std::vector<std::string> extra = {}) {
    return start("rotorguard-controller", with({"--config", config, "--log-level", "warn"}, extra));
  }
  Child& plant(const std::string& config, std::vector<std::string> extra = {}) {
    return start("rotorguard-plant", with({"--config", config, "--status-period", "0"}, extra));
  }
  Child& recorder(const std::string& out, std::vector<std::string> extra = {}) {
    return start("rotorguard-recorder", with({"--out", out}, extra));
  }
  // rotorguard-echo STREAM --reliable --out DIR/FILE.
  Child& echo(const std::string& stream, const std::string& file, std::vector<std::string> extra = {}) {
    return start("rotorguard-echo", with({stream, "--reliable", "--out", dir_.path(file)}, extra),
                 unique("echo-" + stream));
  }

 private:
  struct Member {
    std::string label;
    std::unique_ptr<Child> child;
  };
  static std::vector<std::string> with(std::vector<std::string> args, const std::vector<std::string>& extra) {
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  }
  std::string unique(const std::string& label) const {
    int same = 0;
    for (const auto& m : members_) {
      if (m.label == label || m.label.rfind(label + "-", 0) == 0) ++same;
    }
    return same == 0 ? label : label + "-" + std::to_string(same + 1);
  }

  const TempDir& dir_;
  std::string domain_;
  std::vector<std::string> env_;
  Wrap wrap_;
  std::vector<Member> members_;
};

}  // namespace rotorguard::testing
