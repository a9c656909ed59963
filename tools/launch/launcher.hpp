// Launcher: runs the services of one rotorguard run as child processes and stops
// them together.
//
// Each process runs in its own process group with stdout+stderr on one pipe; every
// line it writes is forwarded whole to LaunchOptions::output as "[name] line" (a
// last line without a newline is forwarded when the pipe closes). The run is over
// when every ends_run process has exited 0, or, without ends_run services, when
// every process has exited 0. A stop (run over, stop requested, or a process that
// died) sends SIGTERM to every process group, waits up to stop_timeout_s and then
// sends SIGKILL; every child is reaped before run() returns.
//
// Single-threaded: run() polls the pipes and reaps children itself; the
// stop_requested callback is polled at least every LaunchOptions::poll_interval.
#pragma once

#include "launch/launch_config.hpp"

#include <sys/types.h>

#include <chrono>
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

namespace rotorguard::launch {

// The exit status of rotorguard-launch.
enum ExitCode : int {
  kExitOk = 0,             // run completed, or stopped on request (SIGINT/SIGTERM)
  kExitStartup = 1,        // launch file or executable error: nothing was started
  kExitServiceFailed = 2,  // a service died unexpectedly or could not be started
};

struct LaunchOptions {
  std::vector<std::string> exec_dirs;           // searched before PATH for a bare exec name
  std::ostream* output = nullptr;               // forwarded lines; nullptr: std::cout
  bool reap_orphans = true;                     // become a child subreaper (PR_SET_CHILD_SUBREAPER)
                                                // and reap services' orphaned children too
  std::chrono::milliseconds poll_interval{50};  // how often stop_requested is polled
};

// What became of one process, for the summary.
struct ProcessOutcome {
  enum class State { kNotStarted, kRunning, kExited, kFailedToStart };
  std::string name;
  State state = State::kNotStarted;
  int wait_status = 0;        // from waitpid, when kExited
  bool stop_sent = false;     // we sent SIGTERM (its exit is not a failure)
  bool killed = false;        // we sent SIGKILL after stop_timeout_s
  std::string text() const;   // "exit 0", "signal 15 (stopped)", "not started", ...
};

class Launcher {
 public:
  // Expands instances and finds every executable; throws config::ConfigError
  // ("<file>:<line>: services[i].exec: ... not found ...") before anything starts.
  Launcher(LaunchConfig config, LaunchOptions options);
  ~Launcher();  // kills and reaps whatever is still running (if run() threw)
  Launcher(const Launcher&) = delete;
  Launcher& operator=(const Launcher&) = delete;

  // Runs to the end of the run and returns its ExitCode. Call once.
  [[nodiscard]] int run(const std::function<bool()>& stop_requested);

  // The processes to start, one per line: name, delay, command line.
  std::string plan() const;
  std::vector<ProcessOutcome> outcomes() const;
  // "plant exit 0, sim signal 15 (stopped)".
  std::string summary() const;
  // The run directory (run_dir or $ROTORGUARD_RUN_DIR, made at construction); "" without.
  const std::string& run_dir() const noexcept { return run_dir_; }

 private:
  using Clock = std::chrono::steady_clock;
  struct Process {
    ProcessOutcome outcome;
    std::string path;
    std::vector<std::string> argv;
    std::vector<std::string> env;
    bool ends_run = false;
    Clock::duration delay{};
    std::string log;       // output file, "" : the pipe
    bool console = false;  // the launcher's stdout
    pid_t pid = -1;
    int fd = -1;
    std::string partial;  // output after the last newline
  };

  void expand(const ServiceConfig& service, const std::vector<std::string>& base_env);
  void start_due();
  void start(Process& p);
  void wait_for_output(std::chrono::milliseconds timeout);
  void read_output(Process& p, bool drain);
  void emit_lines(Process& p, bool flush_partial);
  void reap();
  void on_exit(Process& p, int status);
  void check_run_over();
  void begin_stop(int exit_code, const std::string& reason);
  void kill_stragglers();
  void finish();
  std::chrono::milliseconds next_timeout() const;
  bool any_running() const;
  Process* find(pid_t pid);
  void signal_groups(int sig);

  LaunchConfig config_;
  LaunchOptions options_;
  std::ostream* out_;
  std::vector<Process> processes_;
  std::string run_dir_;
  Clock::time_point started_at_{};
  bool ran_ = false;
  bool stopping_ = false;
  bool killed_ = false;
  Clock::time_point kill_at_{};     // SIGKILL stragglers from here
  Clock::time_point give_up_at_{};  // after SIGKILL: stop waiting for unkillable ones
  int exit_code_ = kExitOk;
};

}  // namespace rotorguard::launch
