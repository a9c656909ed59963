#include "util/app.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <unistd.h>

#include <csignal>
#include <algorithm>
#include <filesystem>
#include <functional>
#include <stdexcept>

namespace rotorguard::util {
namespace {
std::atomic<bool> g_stop{false};
volatile std::sig_atomic_t g_signals_seen = 0;

extern "C" void on_stop_signal(int sig) {
  g_stop.store(true, std::memory_order_relaxed);
  if (++g_signals_seen >= 2) std::signal(sig, SIG_DFL);
}
}  // namespace

void add_common_options(CLI::App& app, CommonOptions& options) {
  app.add_option("--log-level", options.log_level,
                 "Log level: trace, debug, info, warn, error, critical, off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "critical", "off"}))
      ->capture_default_str();
}

void init_logging(const std::string& service, const std::string& level) {
  auto lvl = spdlog::level::from_str(level);
  if (lvl == spdlog::level::off && level != "off") {
    throw std::invalid_argument("unknown log level '" + level + "'");
  }
  auto logger = spdlog::stderr_color_mt(service);
  logger->set_pattern("[%H:%M:%S.%e] [%^%l%$] %v");
  logger->set_level(lvl);
  spdlog::set_default_logger(logger);
}

std::atomic<bool>& install_stop_signals() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  return g_stop;
}

bool stop_requested() noexcept { return g_stop.load(std::memory_order_relaxed); }

std::string executable_dir() {
  std::error_code ec;
  auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return ".";
  return exe.parent_path().string();
}

std::string resolve_shipped(const std::string& rel) {
  namespace fs = std::filesystem;
  if (fs::exists(rel)) return fs::absolute(rel).lexically_normal().string();
  if (fs::path(rel).is_absolute()) return rel;
  const fs::path exe = executable_dir();
  for (const fs::path& candidate : {exe / ".." / ".." / rel, exe / ".." / "share" / "rotorguard" / rel}) {
    if (fs::exists(candidate)) return fs::weakly_canonical(candidate).string();
  }
  return rel;
}

std::string resolve_preset(const std::string& dir, const std::string& preset) {
  namespace fs = std::filesystem;
  const bool bare = preset.find('/') == std::string::npos && fs::path(preset).extension() != ".yaml";
  if (bare) {
    const std::string shipped = resolve_shipped(dir + "/" + preset + ".yaml");
    if (fs::exists(shipped)) return shipped;
  }
  if (fs::exists(preset) || !bare) return fs::absolute(preset).string();
  std::vector<std::string> names;
  const std::string found_dir = fs::path(resolve_shipped(dir + "/")).string();
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(found_dir, ec)) {
    if (e.path().extension() == ".yaml") names.push_back(e.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  std::string list;
  for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
  throw std::invalid_argument("no preset '" + preset + "' in " + dir + " (" + (list.empty() ? "none found" : list) +
                              ") and no file of that name");
}

int run_main(CLI::App& app, int argc, char** argv, const std::function<int()>& body) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    return body();
  } catch (const std::exception& e) {
    if (spdlog::default_logger()) spdlog::critical("{}", e.what());
    else std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
}

}  // namespace rotorguard::util
