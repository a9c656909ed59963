// Test support: start the real rotorguard binaries as child processes, capture
// their output, wait with a timeout, and never leave one running.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace rotorguard::testing {

inline std::string bin(const std::string& name) { return std::string(ROTORGUARD_BIN_DIR) + "/" + name; }
inline std::string source(const std::string& rel) { return std::string(ROTORGUARD_SOURCE_DIR) + "/" + rel; }

// A scratch directory removed at destruction.
class TempDir {
 public:
  TempDir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "rotorguard-test-XXXXXX").string();
    if (!mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
    path_ = tmpl;
  }
  ~TempDir() {
    if (std::getenv("ROTORGUARD_KEEP_TEST_DIRS")) return;
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string file(const std::string& name, const std::string& content) const {
    const std::string p = path_ + "/" + name;
    std::ofstream(p) << content;
    return p;
  }
  std::string path(const std::string& name) const { return path_ + "/" + name; }
  const std::string& dir() const { return path_; }

 private:
  std::string path_;
};

struct ExitStatus {
  bool exited = false;  // false: killed by a signal or timed out
  int code = -1;
  int signal = 0;
  bool timed_out = false;
};

// One child process whose stdout+stderr go to a log file.
class Child {
 public:
  Child(const std::vector<std::string>& argv, const std::string& log_path,
        const std::vector<std::string>& extra_env = {})
      : log_path_(log_path) {
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    std::vector<std::string> env_store;
    for (char** e = environ; *e; ++e) env_store.emplace_back(*e);
    for (const auto& e : extra_env) env_store.push_back(e);
    std::vector<char*> env;
    for (auto& e : env_store) env.push_back(e.data());
    env.push_back(nullptr);
    const int rc = posix_spawn(&pid_, args[0], &fa, nullptr, args.data(), env.data());
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0) throw std::runtime_error("cannot start " + argv[0]);
  }
  ~Child() {
    if (pid_ > 0 && !reaped_) {
      ::kill(pid_, SIGTERM);
      if (!wait(std::chrono::seconds(5)).exited) {
        ::kill(pid_, SIGKILL);
        wait(std::chrono::seconds(5));
      }
    }
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  ExitStatus wait(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (!reaped_) {
      int st = 0;
      const pid_t r = waitpid(pid_, &st, WNOHANG);
      if (r == pid_) {
        reaped_ = true;
        status_.exited = WIFEXITED(st);
        status_.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
        status_.signal = WIFSIGNALED(st) ? WTERMSIG(st) : 0;
        break;
      }
      if (std::chrono::steady_clock::now() >= deadline) {
        ExitStatus s;
        s.timed_out = true;
        return s;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return status_;
  }
  void signal(int sig) { if (!reaped_) ::kill(pid_, sig); }
  pid_t pid() const { return pid_; }
  std::string log() const {
    std::ifstream in(log_path_);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }

 private:
  std::string log_path_;
  pid_t pid_ = -1;
  bool reaped_ = false;
  ExitStatus status_;
};

// Runs one of the project's tools (bin/NAME ARGS...) to its end (up to a
// minute), its output in DIR/NAME.log and in *log.
inline ExitStatus run_tool(const TempDir& dir, const std::string& name, std::vector<std::string> args,
                           std::string* log) {
  args.insert(args.begin(), bin(name));
  Child c(args, dir.path(name + ".log"));
  const ExitStatus st = c.wait(std::chrono::seconds(60));
  *log = c.log();
  return st;
}

}  // namespace rotorguard::testing
