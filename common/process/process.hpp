// Starting and owning child processes, for every part of rotorguard that
// starts one: the launcher and the campaign (spawn_child: its own process
// group, so that a stop reaches its children too and a Ctrl-C in the terminal
// reaches only the parent; stdin from /dev/null; stdout and stderr into one
// pipe, their relative order kept, or into a file), and the tests and
// benches (Child: a process whose output goes to a log file, waited for with
// a timeout, and stopped, then killed, when its owner goes).
#pragma once

#include <sys/types.h>

#include <chrono>
#include <string>
#include <vector>

namespace rotorguard::process {

struct SpawnRequest {
  std::string path;               // executable, as found by find_executable()
  std::vector<std::string> argv;  // argv[0] included
  std::vector<std::string> env;   // complete environment, "KEY=value"
  // The child gets SIGKILL if the launcher dies without stopping it (PR_SET_PDEATHSIG;
  // tied to the thread that spawns, so spawn from a thread that outlives the child).
  bool kill_with_parent = true;
  // >= 0: the child's stdout and stderr go to this descriptor (a terminal, a
  // log file) instead of a new pipe; SpawnedChild::output_fd is then -1.
  int output_to = -1;
  // >= 0 (with output_to): stderr goes here instead, apart from stdout.
  int error_to = -1;
};

struct SpawnedChild {
  pid_t pid = -1;       // also its process group id
  int output_fd = -1;   // read end of the stdout+stderr pipe, non-blocking, close-on-exec (-1 with output_to)
};

// Forks and execs. Returns once the child has exec'd; throws std::system_error if
// fork or exec failed (an exec failure is reported through a close-on-exec pipe).
SpawnedChild spawn_child(const SpawnRequest& request);

// The executable a launch file's `exec` names: with a '/', that path; otherwise the
// first executable regular file of that name in first_dirs, then in $PATH. "" if none.
std::string find_executable(const std::string& exec, const std::vector<std::string>& first_dirs);

// This process's environment ("KEY=value"), then `extra` (a later KEY wins
// where the C library looks it up: the last).
std::vector<std::string> environment_with(const std::vector<std::string>& extra = {});

// Starts argv (argv[0] its path) with its stdout and stderr in `log_path`
// (truncated), this environment and `extra_env`, in its own process group,
// not killed with this process; the caller owns the pid (Child owns it for
// you). Throws std::runtime_error naming the program when it cannot start.
pid_t spawn_logged(const std::vector<std::string>& argv, const std::string& log_path,
                   const std::vector<std::string>& extra_env = {});

struct ExitStatus {
  bool exited = false;  // false: killed by a signal or timed out
  int code = -1;
  int signal = 0;
  bool timed_out = false;
};

// One child process whose stdout and stderr go to a log file (truncated),
// with this environment and `extra_env`. argv[0] is the executable's path.
// Its own process group; it is not killed with this process (a test's or a
// bench's thread may end before it). The destructor stops a child still
// running: SIGTERM, and SIGKILL after 5 s.
class Child {
 public:
  Child(const std::vector<std::string>& argv, const std::string& log_path,
        const std::vector<std::string>& extra_env = {});
  ~Child();
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  // Its exit, or timed_out once `timeout` passes (it then still runs).
  ExitStatus wait(std::chrono::milliseconds timeout);
  void signal(int sig);
  pid_t pid() const { return pid_; }
  std::string log() const;  // what it wrote so far

 private:
  std::string log_path_;
  pid_t pid_ = -1;
  bool reaped_ = false;
  ExitStatus status_;
};

}  // namespace rotorguard::process
