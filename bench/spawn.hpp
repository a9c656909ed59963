// Starting a service process for a bench: stdout and stderr into a log file.
#pragma once

#include <fcntl.h>
#include <spawn.h>
#include <sys/types.h>

#include <stdexcept>
#include <string>
#include <vector>

extern char** environ;

namespace rotorguard::bench {

// argv[0] is the executable's path. Throws std::runtime_error if it cannot start.
inline pid_t spawn(const std::vector<std::string>& argv, const std::string& log) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, args[0], &fa, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw std::runtime_error("cannot start " + argv[0]);
  return pid;
}

}  // namespace rotorguard::bench
