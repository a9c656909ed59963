// Starting one service process: its own process group (so that a stop reaches its
// children too, and a Ctrl-C in the terminal reaches only the launcher), stdin from
// /dev/null, stdout and stderr into one pipe (their relative order is kept).
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

namespace rotorguard::launch {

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

}  // namespace rotorguard::launch
