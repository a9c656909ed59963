// The launch file of rotorguard-launch: which services make up a run.
//
//   name: hover-demo            # run name, used in the launcher's messages
//   stop_timeout_s: 5.0         # [s] SIGTERM -> wait this long -> SIGKILL (default 5)
//   run_dir: output/demo-{time} # optional: made at start ({time}: YYYYmmdd-HHMMSS,
//                               # local); $ROTORGUARD_RUN_DIR, when set, replaces it.
//                               # "{run_dir}" in args, log and env values is this
//                               # directory, and every process gets ROTORGUARD_RUN_DIR
//   dds:                        # optional: the run's DDS settings, given to every
//     domain: 7                 # service as $ROTORGUARD_DOMAIN_ID,
//     topic_prefix: fleet-a/    # $ROTORGUARD_TOPIC_PREFIX and
//     profiles: config/dds/multi-host.xml  # $FASTRTPS_DEFAULT_PROFILES_FILE (a
//                               # service's own env overrides them)
//   services:                   # at least one; started in this order
//     - name: plant             # output lines are prefixed "[plant] "; unique;
//                               # letters, digits, '_' and '-' ('.' is for instances)
//       exec: rotorguard-plant  # a bare name is looked up next to rotorguard-launch
//                               # (build/bin), then in PATH; a name with '/' is a path
//                               # relative to the working directory
//       args: [--config, config/plant/hover.yaml]  # default []; relative paths are
//                               # the working directory's (the launcher's)
//       ends_run: true          # default false; the run is over when every ends_run
//                               # process has exited 0: the others are stopped, exit 0
//       instances: 1            # default 1, in [1, 256]; N > 1 starts plant.0 .. plant.N-1;
//                               # "{instance}" (0 .. N-1) and "{instances}" (N) in args,
//                               # log and env values are the instance's, e.g.
//                               # [--vehicles, 1-32, --share, "{instance}/{instances}"]
//       env: {KEY: value}       # default {}; added to the launcher's environment.
//                               # Every process also gets ROTORGUARD_INSTANCE=<i> and
//                               # ROTORGUARD_INSTANCES=<N> (0 and 1 for a single one)
//       delay_s: 0.0            # [s] default 0, in [0, 3600]; start delay from run start
//       log: "{run_dir}/plant.log"  # optional: output into this file (appended), not
//                               # the launcher's output; with N instances and no
//                               # {instance} in it, plant.0.log .. plant.N-1.log
//       console: false          # default false: true gives the process the launcher's
//                               # terminal (stdout) as is, unprefixed (a live display
//                               # such as rotorguard-monitor); not with log
//
// `rotorguard-launch --schema` prints the same as a table (launch_schema().describe()).
#pragma once

#include "config/schema.hpp"

#include <string>
#include <utility>
#include <vector>
#include "config/print_schema.hpp"

namespace rotorguard::launch {

// Where a value was written, so that errors found after loading (an executable that
// is not found) still read "<file>:<line>: <key>: ...".
struct Origin {
  std::string file = "<launch config>";
  int line = 0;
  std::string key;
};

struct ServiceConfig {
  std::string name;                                        // log prefix "[name]"; unique
  std::string exec;                                        // bare name or path, as written
  std::vector<std::string> args;                           // argv[1..]
  bool ends_run = false;                                   // exit 0 of all such ends the run
  int instances = 1;                                       // copies: name.0 .. name.N-1
  std::vector<std::pair<std::string, std::string>> env;    // extra environment, in order
  double delay_s = 0.0;                                    // [s] start delay after run start
  std::string log;                                         // output file ("" : the launcher's output)
  bool console = false;                                    // the launcher's stdout, unprefixed
  Origin exec_origin;                                      // where `exec` was written
};

struct LaunchConfig {
  std::string name = "run";                // run name, in the launcher's messages
  double stop_timeout_s = 5.0;             // [s] from SIGTERM to SIGKILL
  std::string run_dir;                     // pattern ({time}); "" : none
  std::vector<std::pair<std::string, std::string>> env;  // from `dds`: every service's environment
  std::vector<ServiceConfig> services;     // in start order
};

// The schema of a launch file (see the file comment).
config::Schema launch_schema();
config::FileSchema launch_file_schema();

// Loads and validates a launch file: schema errors, invalid or duplicate service names
// (also after instance expansion) and bad env entries throw config::ConfigError.
LaunchConfig load_launch_config(const std::string& path);

}  // namespace rotorguard::launch
