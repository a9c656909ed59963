// What every rotorguard binary shares: the --log-level flag, spdlog set-up, signal
// handling for a clean stop, and finding shipped files (config/) from the build
// tree or an installed prefix.
#pragma once

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <atomic>
#include <functional>
#include <initializer_list>
#include <string>

namespace rotorguard::util {

struct CommonOptions {
  std::string log_level = "info";  // trace, debug, info, warn, error, critical, off
};

// Adds --log-level to app.
void add_common_options(CLI::App& app, CommonOptions& options);

// Sets up the default spdlog logger for a service: "[time] [level] message" on
// stderr, at the given level. Throws std::invalid_argument on an unknown level.
void init_logging(const std::string& service, const std::string& level);

// Installs SIGINT/SIGTERM handlers that set the returned flag (async-signal-safe).
// Call once, before creating DDS entities. A second signal of the same kind after
// the first one restores the default action, so a stuck process can still be killed.
std::atomic<bool>& install_stop_signals();
bool stop_requested() noexcept;

// Directory of the running executable.
std::string executable_dir();

// Resolves a path to a shipped file given relative to the repository or install
// root (e.g. "config/vehicles/iris.yaml"): an existing path as given (absolute, or
// relative to the working directory) wins; then <exe>/../../<rel> (build tree:
// build/bin), then <exe>/../share/rotorguard/<rel> (installed). Returns the path
// as given when none exists, so that the caller's error names it.
std::string resolve_shipped(const std::string& rel);
// A --preset argument: a bare name (no '/', no .yaml) is the shipped
// <dir>/<name>.yaml (resolve_shipped) when there is one; anything else a
// file, made absolute. A bare name that is neither throws
// std::invalid_argument listing the shipped presets.
std::string resolve_preset(const std::string& dir, const std::string& preset);

// Runs body() inside the one try/catch of a main(): exceptions become one clear
// message and exit code 1; CLI11 parse errors follow CLI11's conventions.
int run_main(CLI::App& app, int argc, char** argv, const std::function<int()>& body);

}  // namespace rotorguard::util
