// rotorguard-launch FILE.yaml: starts the services of one run, forwards their output
// with a "[name] " prefix and stops them all together (see launcher.hpp).
#include "launch/launcher.hpp"
#include "util/app.hpp"
#include "config/print_schema.hpp"

#include <csignal>
#include <iostream>

namespace {

constexpr const char* kFooter = R"(Launch file (YAML; --schema prints every key with its type, range and default):
  name: hover-demo             run name, used in the launcher's messages
  stop_timeout: 5.0            [s] SIGTERM -> wait -> SIGKILL (default 5)
  services:                    started in order, each in its own process group
    - name: plant              its output lines are prefixed "[plant] "; unique
      exec: rotorguard-plant   a bare name is looked up next to rotorguard-launch,
                               then in PATH; a name with '/' is a path
      args: [--config, config/plant/hover.yaml]
      ends_run: true           the run is complete when every ends_run service
                               has exited 0 (default false)
      instances: 1             N copies named plant.0 ..; each gets ROTORGUARD_INSTANCE
                               and ROTORGUARD_INSTANCES in its environment
      env: {KEY: value}        extra environment
      delay: 0.0               [s] start delay
  Services run in the launcher's working directory; relative paths in args are its.

Stopping: when the run is complete, a service dies, or on SIGINT/SIGTERM, every
service's process group gets SIGTERM, then SIGKILL after stop_timeout. Without
an ends_run service, the run lasts until a signal, a death, or until every
service has exited 0.

Exit status:
  0  the run completed, or a stop was requested with SIGINT/SIGTERM (a requested
     stop is a clean end of the run)
  1  nothing was started: bad command line, launch file error
     ("file:line: key: what"), executable not found
  2  a service died unexpectedly (non-zero exit or a signal) or could not be
     started; the others were stopped)";

}  // namespace

int main(int argc, char** argv) {
  namespace util = rotorguard::util;
  namespace launch = rotorguard::launch;

  CLI::App app{"Starts the services of one rotorguard run as child processes, forwards their output "
               "line by line as \"[name] line\" on stdout (the launcher's own messages go to stderr) "
               "and stops them all together.",
               "rotorguard-launch"};
  app.footer(kFooter);
  util::CommonOptions common;
  util::add_common_options(app, common);
  std::string file;
  bool check_only = false;
  bool print_schema = false;
  auto* file_opt = app.add_option("file", file, "Launch file, e.g. config/launch/hover-demo.yaml (also found "
                                                "relative to the build tree or install prefix)")
                       ->type_name("FILE.yaml");
  app.add_flag("--check", check_only, "Validate the launch file, find the executables, print the plan; start nothing");
  app.add_flag("--schema", print_schema, "Print the launch file schema and exit")->excludes(file_opt);

  rotorguard::config::add_print_schema(app, "rotorguard-launch", {rotorguard::launch::launch_file_schema()});

  return util::run_main(app, argc, argv, [&]() -> int {
    if (print_schema) {
      std::cout << launch::launch_schema().describe();
      return launch::kExitOk;
    }
    util::init_logging("launch", common.log_level);
    if (file.empty()) throw std::runtime_error("no launch file given (see --help)");
    launch::LaunchOptions options;
    options.exec_dirs = {util::executable_dir()};
    launch::Launcher launcher(launch::load_launch_config(util::resolve_shipped(file)), options);
    if (check_only) {
      std::cout << launcher.plan();
      return launch::kExitOk;
    }
    // A closed stdout (| head) must not kill the launcher and orphan the services.
    std::signal(SIGPIPE, SIG_IGN);
    util::install_stop_signals();
    return launcher.run([] { return util::stop_requested(); });
  });
}
