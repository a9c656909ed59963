#include "process/process.hpp"

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <thread>

extern char** environ;

namespace rotorguard::process {
namespace {

[[noreturn]] void throw_errno(const std::string& what) { throw std::system_error(errno, std::generic_category(), what); }

std::vector<char*> c_strings(const std::vector<std::string>& items) {
  std::vector<char*> out;
  for (const auto& s : items) out.push_back(const_cast<char*>(s.c_str()));
  out.push_back(nullptr);
  return out;
}

// Runs in the forked child: only async-signal-safe calls until execve.
[[noreturn]] void exec_child(const SpawnRequest& req, char* const* argv, char* const* envp, pid_t parent,
                             int out_fd, int stderr_fd, int devnull_fd, int error_fd) {
  setpgid(0, 0);
  if (req.kill_with_parent) {
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(127);  // the launcher died before prctl took effect
  }
  // A clean signal state: the launcher ignores SIGPIPE and may block signals.
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  sigemptyset(&dfl.sa_mask);
  for (int sig : {SIGINT, SIGTERM, SIGPIPE, SIGHUP, SIGQUIT, SIGCHLD}) sigaction(sig, &dfl, nullptr);
  sigset_t none;
  sigemptyset(&none);
  sigprocmask(SIG_SETMASK, &none, nullptr);
  if (dup2(out_fd, STDOUT_FILENO) < 0 || dup2(stderr_fd >= 0 ? stderr_fd : out_fd, STDERR_FILENO) < 0 ||
      dup2(devnull_fd, STDIN_FILENO) < 0) {
    const int e = errno;
    (void)!write(error_fd, &e, sizeof e);
    _exit(127);
  }
  execve(req.path.c_str(), argv, envp);
  const int e = errno;
  (void)!write(error_fd, &e, sizeof e);
  _exit(127);
}

}  // namespace

SpawnedChild spawn_child(const SpawnRequest& req) {
  // Everything the child needs exists before fork(): it may not allocate.
  const std::vector<char*> argv = c_strings(req.argv);
  const std::vector<char*> envp = c_strings(req.env);
  // Close-on-exec everywhere, so that no child inherits another's pipe (which would
  // keep that pipe open after its owner exited).
  int out[2] = {-1, -1};
  int err[2];
  if (req.output_to >= 0) {
    // The child's copy must survive exec: a duplicate without close-on-exec is made in the child by dup2.
    out[1] = fcntl(req.output_to, F_DUPFD_CLOEXEC, 3);
    if (out[1] < 0) throw_errno("dup");
  } else if (pipe2(out, O_CLOEXEC) != 0) {
    throw_errno("pipe");
  }
  int stderr_fd = -1;
  if (req.output_to >= 0 && req.error_to >= 0) {
    stderr_fd = fcntl(req.error_to, F_DUPFD_CLOEXEC, 3);
    if (stderr_fd < 0) {
      const int e = errno;
      close(out[1]);
      throw std::system_error(e, std::generic_category(), "dup");
    }
  }
  if (pipe2(err, O_CLOEXEC) != 0) {
    const int e = errno;
    if (out[0] >= 0) close(out[0]);
    close(out[1]);
    if (stderr_fd >= 0) close(stderr_fd);
    throw std::system_error(e, std::generic_category(), "pipe");
  }
  const int devnull = open("/dev/null", O_RDONLY | O_CLOEXEC);
  const pid_t parent = getpid();
  const pid_t pid = devnull < 0 ? -1 : fork();
  if (pid == 0) exec_child(req, argv.data(), envp.data(), parent, out[1], stderr_fd, devnull, err[1]);
  const int fork_errno = errno;
  close(out[1]);
  if (stderr_fd >= 0) close(stderr_fd);
  close(err[1]);
  if (devnull >= 0) close(devnull);
  if (pid < 0) {
    if (out[0] >= 0) close(out[0]);
    close(err[0]);
    throw std::system_error(fork_errno, std::generic_category(), devnull < 0 ? "open /dev/null" : "fork");
  }
  // Also from here, so the group exists whichever side runs first (EACCES once the
  // child has exec'd is harmless: it did it itself).
  setpgid(pid, pid);
  int exec_errno = 0;
  ssize_t n;
  do {
    n = read(err[0], &exec_errno, sizeof exec_errno);
  } while (n < 0 && errno == EINTR);
  close(err[0]);
  if (n == static_cast<ssize_t>(sizeof exec_errno)) {
    int status;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    if (out[0] >= 0) close(out[0]);
    throw std::system_error(exec_errno, std::generic_category(), "exec " + req.path);
  }
  if (out[0] >= 0) fcntl(out[0], F_SETFL, fcntl(out[0], F_GETFL) | O_NONBLOCK);
  return {pid, out[0]};
}

namespace {
bool is_executable_file(const std::string& path) {
  struct stat st {};
  return stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode) && access(path.c_str(), X_OK) == 0;
}
}  // namespace

std::string find_executable(const std::string& exec, const std::vector<std::string>& first_dirs) {
  if (exec.empty()) return "";
  if (exec.find('/') != std::string::npos) return is_executable_file(exec) ? exec : "";
  std::vector<std::string> dirs = first_dirs;
  const char* path_env = std::getenv("PATH");
  std::istringstream path(path_env ? path_env : "/usr/local/bin:/usr/bin:/bin");
  for (std::string dir; std::getline(path, dir, ':');) dirs.push_back(dir.empty() ? "." : dir);
  for (const auto& dir : dirs) {
    const std::string candidate = dir + "/" + exec;
    if (is_executable_file(candidate)) return candidate;
  }
  return "";
}

std::vector<std::string> environment_with(const std::vector<std::string>& extra) {
  std::vector<std::string> env;
  for (char** e = environ; *e; ++e) env.emplace_back(*e);
  env.insert(env.end(), extra.begin(), extra.end());
  return env;
}

pid_t spawn_logged(const std::vector<std::string>& argv, const std::string& log_path,
                   const std::vector<std::string>& extra_env) {
  if (argv.empty()) throw std::invalid_argument("spawn_logged: no argv");
  const int log = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (log < 0) throw_errno("cannot open " + log_path);
  SpawnRequest r;
  r.path = argv[0];
  r.argv = argv;
  r.env = environment_with(extra_env);
  r.kill_with_parent = false;
  r.output_to = log;
  pid_t pid = -1;
  try {
    pid = spawn_child(r).pid;
  } catch (const std::system_error& e) {
    ::close(log);
    throw std::runtime_error("cannot start " + argv[0] + ": " + e.what());
  }
  ::close(log);
  return pid;
}

Child::Child(const std::vector<std::string>& argv, const std::string& log_path,
             const std::vector<std::string>& extra_env)
    : log_path_(log_path), pid_(spawn_logged(argv, log_path, extra_env)) {}

Child::~Child() {
  if (pid_ > 0 && !reaped_) {
    ::kill(pid_, SIGTERM);
    if (!wait(std::chrono::seconds(5)).exited) {
      ::kill(pid_, SIGKILL);
      wait(std::chrono::seconds(5));
    }
  }
}

ExitStatus Child::wait(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!reaped_) {
    int st = 0;
    const pid_t r = ::waitpid(pid_, &st, WNOHANG);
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

void Child::signal(int sig) {
  if (!reaped_) ::kill(pid_, sig);
}

std::string Child::log() const {
  std::ifstream in(log_path_);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace rotorguard::process
