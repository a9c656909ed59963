#include "launch/launcher.hpp"

#include "process/process.hpp"

#include <poll.h>
#include <spdlog/fmt/fmt.h>
#include <spdlog/spdlog.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fcntl.h>

#include <algorithm>
#include <cerrno>
#include <ctime>
#include <filesystem>
#include <csignal>
#include <iostream>
#include <set>
#include <stdexcept>
#include <system_error>
#include <thread>

extern char** environ;

namespace rotorguard::launch {

using namespace std::chrono_literals;
using std::chrono::milliseconds;

namespace {

// A line longer than this is forwarded in pieces, so that a child that never
// writes a newline cannot grow the launcher's memory without bound.
constexpr std::size_t kMaxLine = 64 * 1024;
// After SIGKILL a process is gone within milliseconds unless it is stuck in the
// kernel (uninterruptible I/O); the launcher does not wait for it forever.
constexpr auto kKillGrace = 2s;
// How long finish() waits for orphaned grandchildren to be reaped.
constexpr auto kOrphanGrace = 500ms;

std::string status_text(int status) {
  if (WIFEXITED(status)) return "exit " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return "signal " + std::to_string(WTERMSIG(status));
  return "status " + std::to_string(status);
}

std::string join(const std::vector<std::string>& items, const std::string& sep) {
  std::string out;
  for (const auto& s : items) out += (out.empty() ? "" : sep) + s;
  return out;
}

std::string quoted_command(const std::string& path, const std::vector<std::string>& argv) {
  std::string out = path;
  for (std::size_t i = 1; i < argv.size(); ++i) {
    const std::string& a = argv[i];
    const bool plain = !a.empty() && a.find_first_of(" \t\n'\"\\$;&|<>*?()") == std::string::npos;
    out += plain ? " " + a : " '" + a + "'";
  }
  return out;
}

// The launcher's environment with extra entries added or replaced.
std::vector<std::string> merge_env(const std::vector<std::string>& base,
                                   const std::vector<std::pair<std::string, std::string>>& extra) {
  std::vector<std::string> out = base;
  for (const auto& [key, value] : extra) {
    const std::string prefix = key + "=";
    out.erase(std::remove_if(out.begin(), out.end(), [&](const std::string& e) { return e.rfind(prefix, 0) == 0; }),
              out.end());
    out.push_back(prefix + value);
  }
  return out;
}

// Every "{run_dir}" in `text` (of service `service`) replaced by `dir`; without
// a run directory it would silently become "" ("/x.log": the root): refused.
std::string with_run_dir(std::string text, const std::string& dir, const std::string& service) {
  static const std::string kKey = "{run_dir}";
  if (dir.empty() && text.find(kKey) != std::string::npos) {
    throw std::invalid_argument("launch: " + service + " uses {run_dir}, but the launch file has no run_dir");
  }
  for (std::size_t at = 0; (at = text.find(kKey, at)) != std::string::npos; at += dir.size()) {
    text.replace(at, kKey.size(), dir);
  }
  return text;
}

// "{instance}" and "{instances}" in `text` replaced by the instance's index and count.
std::string with_instance(std::string text, int index, int count) {
  for (const auto& [key, value] : {std::pair<std::string, std::string>{"{instance}", std::to_string(index)},
                                   {"{instances}", std::to_string(count)}}) {
    for (std::size_t at = 0; (at = text.find(key, at)) != std::string::npos; at += value.size()) {
      text.replace(at, key.size(), value);
    }
  }
  return text;
}

std::string local_time_stamp() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  localtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%d-%H%M%S", &tm);
  return buf;
}

}  // namespace

std::string ProcessOutcome::text() const {
  switch (state) {
    case State::kNotStarted: return "not started";
    case State::kRunning: return "still running";
    case State::kFailedToStart: return "failed to start";
    case State::kExited: break;
  }
  std::string out = status_text(wait_status);
  if (killed) out += " (SIGKILL after stop timeout)";
  else if (stop_sent) out += " (stopped)";
  return out;
}

// ---------------------------------------------------------------------------------
Launcher::Launcher(LaunchConfig config, LaunchOptions options)
    : config_(std::move(config)), options_(std::move(options)), out_(options_.output ? options_.output : &std::cout) {
  if (config_.services.empty()) throw std::invalid_argument("launch: a run needs at least one service");
  if (!(config_.stop_timeout_s >= 0)) throw std::invalid_argument("launch: stop_timeout_s must be >= 0");
  std::vector<std::string> base_env;
  for (char** e = environ; e && *e; ++e) base_env.emplace_back(*e);
  if (!config_.run_dir.empty()) {
    const char* env_dir = std::getenv("ROTORGUARD_RUN_DIR");
    run_dir_ = env_dir && *env_dir ? env_dir : config_.run_dir;
    for (std::size_t at; (at = run_dir_.find("{time}")) != std::string::npos;) run_dir_.replace(at, 6, local_time_stamp());
    std::error_code ec;
    std::filesystem::create_directories(run_dir_, ec);
    if (ec) throw std::runtime_error("launch: cannot make the run directory " + run_dir_ + ": " + ec.message());
    base_env = merge_env(base_env, {{"ROTORGUARD_RUN_DIR", run_dir_}});
  }
  base_env = merge_env(base_env, config_.env);
  for (const auto& s : config_.services) expand(s, base_env);
  std::set<std::string> names;
  for (const auto& p : processes_) {
    if (!names.insert(p.outcome.name).second) {
      throw std::invalid_argument("launch: duplicate service name '" + p.outcome.name + "'");
    }
  }
}

void Launcher::expand(const ServiceConfig& s, const std::vector<std::string>& base_env) {
  if (s.instances < 1) throw std::invalid_argument("launch: " + s.name + ": instances must be >= 1");
  if (!(s.delay_s >= 0)) throw std::invalid_argument("launch: " + s.name + ": delay_s must be >= 0");
  const std::string path = process::find_executable(s.exec, options_.exec_dirs);
  if (path.empty()) {
    const std::string what =
        s.exec.find('/') != std::string::npos
            ? "'" + s.exec + "' is not an executable file"
            : "executable '" + s.exec + "' not found in " +
                  (options_.exec_dirs.empty() ? std::string() : join(options_.exec_dirs, ", ") + " or ") + "PATH";
    const std::string key = s.exec_origin.key.empty() ? "services." + s.name + ".exec" : s.exec_origin.key;
    throw config::ConfigError(s.exec_origin.file, s.exec_origin.line, key, what);
  }
  for (int i = 0; i < s.instances; ++i) {
    Process p;
    p.outcome.name = s.instances > 1 ? s.name + "." + std::to_string(i) : s.name;
    p.path = path;
    p.argv.push_back(s.exec);
    for (const auto& a : s.args) p.argv.push_back(with_instance(with_run_dir(a, run_dir_, s.name), i, s.instances));
    auto extra = s.env;
    for (auto& kv : extra) kv.second = with_instance(with_run_dir(kv.second, run_dir_, s.name), i, s.instances);
    p.log = with_instance(with_run_dir(s.log, run_dir_, s.name), i, s.instances);
    if (s.instances > 1 && !p.log.empty() && s.log.find("{instance}") == std::string::npos) {
      const auto dot = p.log.rfind('.');
      const auto slash = p.log.rfind('/');
      const std::string tag = "." + std::to_string(i);
      p.log = dot != std::string::npos && (slash == std::string::npos || dot > slash)
                  ? p.log.substr(0, dot) + tag + p.log.substr(dot)
                  : p.log + tag;
    }
    p.console = s.console;
    extra.emplace_back("ROTORGUARD_INSTANCE", std::to_string(i));
    extra.emplace_back("ROTORGUARD_INSTANCES", std::to_string(s.instances));
    p.env = merge_env(base_env, extra);
    p.ends_run = s.ends_run;
    p.delay = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s.delay_s));
    processes_.push_back(std::move(p));
  }
}

Launcher::~Launcher() {
  for (auto& p : processes_) {
    if (p.outcome.state == ProcessOutcome::State::kRunning) {
      kill(-p.pid, SIGKILL);
      while (waitpid(p.pid, nullptr, 0) < 0 && errno == EINTR) {
      }
    }
    if (p.fd >= 0) close(p.fd);
  }
}

// ---------------------------------------------------------------------------------
int Launcher::run(const std::function<bool()>& stop_requested) {
  if (ran_) throw std::logic_error("Launcher::run() may be called only once");
  ran_ = true;
  // Orphans of a service (a shell's background job) are re-parented to us instead
  // of init, so that they are reaped here; and a SIGCHLD inherited as SIG_IGN would
  // make waitpid() blind to every exit.
  if (options_.reap_orphans) prctl(PR_SET_CHILD_SUBREAPER, 1);
  std::signal(SIGCHLD, SIG_DFL);
  started_at_ = Clock::now();
  spdlog::info("{}: starting {} process(es)", config_.name, processes_.size());
  for (;;) {
    if (!stopping_) {
      if (stop_requested()) begin_stop(kExitOk, "stop requested");
      else start_due();
    }
    if (stopping_ && !any_running()) break;
    wait_for_output(next_timeout());
    reap();
    if (!stopping_) {
      check_run_over();
    } else if (!killed_ && Clock::now() >= kill_at_) {
      kill_stragglers();
    } else if (killed_ && any_running() && Clock::now() >= give_up_at_) {
      spdlog::error("{}: some processes survive SIGKILL (stuck in the kernel?); giving up on them", config_.name);
      break;
    }
  }
  finish();
  return exit_code_;
}

void Launcher::start_due() {
  const auto now = Clock::now();
  for (auto& p : processes_) {
    if (p.outcome.state == ProcessOutcome::State::kNotStarted && now >= started_at_ + p.delay) {
      start(p);
      if (stopping_) return;
    }
  }
}

void Launcher::start(Process& p) {
  try {
    process::SpawnRequest req{p.path, p.argv, p.env, true};
    int log_fd = -1;
    if (!p.log.empty()) {
      log_fd = open(p.log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
      if (log_fd < 0) throw std::system_error(errno, std::generic_category(), "open " + p.log);
      req.output_to = log_fd;
    } else if (p.console) {
      req.output_to = STDOUT_FILENO;
    }
    process::SpawnedChild child;
    try {
      child = process::spawn_child(req);
    } catch (...) {
      if (log_fd >= 0) close(log_fd);
      throw;
    }
    if (log_fd >= 0) close(log_fd);
    p.pid = child.pid;
    p.fd = child.output_fd;
    p.outcome.state = ProcessOutcome::State::kRunning;
    spdlog::info("{}: started {} (pid {}): {}{}", config_.name, p.outcome.name, p.pid, quoted_command(p.path, p.argv),
                 p.log.empty() ? "" : " > " + p.log);
  } catch (const std::system_error& e) {
    p.outcome.state = ProcessOutcome::State::kFailedToStart;
    spdlog::error("{}: cannot start {}: {}", config_.name, p.outcome.name, e.what());
    begin_stop(kExitServiceFailed, "could not start " + p.outcome.name);
  }
}

// ---------------------------------------------------------------------------------
void Launcher::wait_for_output(milliseconds timeout) {
  std::vector<pollfd> fds;
  std::vector<Process*> owners;
  for (auto& p : processes_) {
    if (p.fd >= 0) {
      fds.push_back({p.fd, POLLIN, 0});
      owners.push_back(&p);
    }
  }
  if (fds.empty()) {
    std::this_thread::sleep_for(timeout);
    return;
  }
  // A stop signal interrupts poll() (EINTR): the loop then checks stop_requested.
  if (poll(fds.data(), fds.size(), static_cast<int>(timeout.count())) <= 0) return;
  for (std::size_t i = 0; i < fds.size(); ++i) {
    if (fds[i].revents & (POLLIN | POLLHUP | POLLERR)) read_output(*owners[i], false);
  }
}

void Launcher::read_output(Process& p, bool drain) {
  if (p.fd < 0) return;
  char buf[16 * 1024];
  bool eof = false;
  // Bounded, so that one chatty process cannot starve the others or a stop.
  for (int reads = 0; reads < (drain ? 256 : 16); ++reads) {
    const ssize_t n = read(p.fd, buf, sizeof buf);
    if (n > 0) {
      p.partial.append(buf, static_cast<std::size_t>(n));
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) break;
    eof = true;  // every writer has closed the pipe (or it failed for good)
    close(p.fd);
    p.fd = -1;
    break;
  }
  emit_lines(p, eof);
}

void Launcher::emit_lines(Process& p, bool flush_partial) {
  const std::string prefix = "[" + p.outcome.name + "] ";
  std::string batch;
  std::size_t begin = 0;
  for (std::size_t nl; (nl = p.partial.find('\n', begin)) != std::string::npos; begin = nl + 1) {
    batch += prefix;
    batch.append(p.partial, begin, nl - begin + 1);
  }
  p.partial.erase(0, begin);
  if (!p.partial.empty() && (flush_partial || p.partial.size() >= kMaxLine)) {
    batch += prefix + p.partial + "\n";
    p.partial.clear();
  }
  // One write per batch of whole lines: lines of different services never mix.
  if (!batch.empty()) {
    out_->write(batch.data(), static_cast<std::streamsize>(batch.size()));
    out_->flush();
  }
}

// ---------------------------------------------------------------------------------
void Launcher::reap() {
  if (!options_.reap_orphans) {
    for (auto& p : processes_) {
      int status = 0;
      if (p.outcome.state == ProcessOutcome::State::kRunning && waitpid(p.pid, &status, WNOHANG) == p.pid) {
        on_exit(p, status);
      }
    }
    return;
  }
  for (;;) {
    int status = 0;
    const pid_t pid = waitpid(-1, &status, WNOHANG);
    if (pid < 0 && errno == EINTR) continue;
    if (pid <= 0) return;
    if (Process* p = find(pid)) on_exit(*p, status);
    else spdlog::debug("{}: reaped orphaned descendant (pid {}, {})", config_.name, pid, status_text(status));
  }
}

void Launcher::on_exit(Process& p, int status) {
  p.outcome.state = ProcessOutcome::State::kExited;
  p.outcome.wait_status = status;
  read_output(p, true);  // its last words before our message about it
  if (stopping_) {
    spdlog::debug("{}: {} stopped ({})", config_.name, p.outcome.name, status_text(status));
    return;
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    spdlog::error("{}: {} died unexpectedly ({})", config_.name, p.outcome.name, status_text(status));
    begin_stop(kExitServiceFailed, p.outcome.name + " died");
    return;
  }
  if (!p.ends_run) {
    spdlog::info("{}: {} exited (exit 0)", config_.name, p.outcome.name);
    return;
  }
  const bool all_done = std::all_of(processes_.begin(), processes_.end(), [](const Process& q) {
    return !q.ends_run || q.outcome.state == ProcessOutcome::State::kExited;
  });
  if (all_done) begin_stop(kExitOk, p.outcome.name + " finished: the run is complete");
  else spdlog::info("{}: {} finished (exit 0); waiting for the other ends_run services", config_.name, p.outcome.name);
}

void Launcher::check_run_over() {
  const bool pending = std::any_of(processes_.begin(), processes_.end(), [](const Process& p) {
    return p.outcome.state == ProcessOutcome::State::kNotStarted;
  });
  if (!pending && !any_running()) begin_stop(kExitOk, "every service has exited");
}

void Launcher::begin_stop(int exit_code, const std::string& reason) {
  stopping_ = true;
  exit_code_ = exit_code;
  std::size_t running = 0;
  for (auto& p : processes_) {
    if (p.outcome.state == ProcessOutcome::State::kRunning) {
      p.outcome.stop_sent = true;
      ++running;
    }
  }
  if (running > 0) {
    spdlog::info("{}: {}; stopping {} process(es) (SIGTERM, SIGKILL after {} s)", config_.name, reason, running,
                 config_.stop_timeout_s);
  } else {
    spdlog::info("{}: {}", config_.name, reason);
  }
  signal_groups(SIGTERM);
  kill_at_ = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                std::chrono::duration<double>(config_.stop_timeout_s));
}

void Launcher::kill_stragglers() {
  killed_ = true;
  for (auto& p : processes_) {
    if (p.outcome.state == ProcessOutcome::State::kRunning) {
      spdlog::warn("{}: {} did not stop within {} s of SIGTERM; sending SIGKILL", config_.name, p.outcome.name,
                   config_.stop_timeout_s);
      p.outcome.killed = true;
    }
  }
  signal_groups(SIGKILL);
  give_up_at_ = Clock::now() + kKillGrace;
}

// The whole process group: a shell's children go with it. A group whose leader has
// exited is signalled only while it still has members (kill(-pgid, 0) succeeds), so
// that a recycled id is never hit.
void Launcher::signal_groups(int sig) {
  for (auto& p : processes_) {
    if (p.pid <= 0) continue;
    if (p.outcome.state == ProcessOutcome::State::kRunning || kill(-p.pid, 0) == 0) kill(-p.pid, sig);
  }
}

void Launcher::finish() {
  // Descendants that outlived their service (in its group) do not outlive the run.
  signal_groups(SIGKILL);
  if (options_.reap_orphans) {
    const auto deadline = Clock::now() + kOrphanGrace;
    for (;;) {
      const pid_t pid = waitpid(-1, nullptr, WNOHANG);
      if (pid > 0 || (pid < 0 && errno == EINTR)) continue;
      if (pid < 0 || Clock::now() >= deadline) break;  // ECHILD: nothing left
      std::this_thread::sleep_for(10ms);
    }
  }
  for (auto& p : processes_) {
    read_output(p, true);
    if (p.fd >= 0) {  // a descendant outside the group still holds the pipe
      emit_lines(p, true);
      close(p.fd);
      p.fd = -1;
    }
  }
  spdlog::info("{}: summary: {} -> exit {}", config_.name, summary(), exit_code_);
}

// ---------------------------------------------------------------------------------
milliseconds Launcher::next_timeout() const {
  const auto now = Clock::now();
  auto until = [&](Clock::time_point t) {
    return std::max(0ms, std::chrono::ceil<milliseconds>(t - now));
  };
  milliseconds timeout = options_.poll_interval;
  if (!stopping_) {
    for (const auto& p : processes_) {
      if (p.outcome.state == ProcessOutcome::State::kNotStarted) timeout = std::min(timeout, until(started_at_ + p.delay));
    }
  } else {
    timeout = std::min(timeout, until(killed_ ? give_up_at_ : kill_at_));
  }
  return timeout;
}

bool Launcher::any_running() const {
  return std::any_of(processes_.begin(), processes_.end(),
                     [](const Process& p) { return p.outcome.state == ProcessOutcome::State::kRunning; });
}

Launcher::Process* Launcher::find(pid_t pid) {
  for (auto& p : processes_) {
    if (p.pid == pid && p.outcome.state == ProcessOutcome::State::kRunning) return &p;
  }
  return nullptr;
}

std::string Launcher::plan() const {
  std::string out;
  for (const auto& p : processes_) {
    out += p.outcome.name + ": " + quoted_command(p.path, p.argv);
    if (p.ends_run) out += "  [ends_run]";
    if (!p.log.empty()) out += "  [log " + p.log + "]";
    if (p.console) out += "  [console]";
    if (p.delay > Clock::duration::zero()) {
      out += fmt::format("  [delay {:g} s]", std::chrono::duration<double>(p.delay).count());
    }
    out += "\n";
  }
  return out;
}

std::vector<ProcessOutcome> Launcher::outcomes() const {
  std::vector<ProcessOutcome> out;
  for (const auto& p : processes_) out.push_back(p.outcome);
  return out;
}

std::string Launcher::summary() const {
  std::vector<std::string> parts;
  for (const auto& p : processes_) parts.push_back(p.outcome.name + " " + p.outcome.text());
  return join(parts, ", ");
}

}  // namespace rotorguard::launch
