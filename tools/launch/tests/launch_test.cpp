// Scenario tests of the rotorguard-launch binary: it is run as a subprocess on
// small launch files whose services are /bin/sh one-liners, and its stdout,
// stderr, exit status and the fate of its children are checked.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#ifndef LAUNCH_BIN
#error "LAUNCH_BIN must name the rotorguard-launch binary"
#endif

#include "process/process.hpp"

namespace {

namespace fs = std::filesystem;
namespace process = rotorguard::process;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

struct Result {
  int exit_code = -1;   // -1 if it did not exit normally
  int signal = 0;       // the signal that ended it, if any
  std::string out;      // stdout: the services' prefixed lines
  std::string err;      // stderr: the launcher's log
  double seconds = 0;   // wall time from start to exit
};

bool gone(pid_t pid) { return kill(pid, 0) == -1 && errno == ESRCH; }

class LaunchTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (fs::temp_directory_path() / "rg_launch_XXXXXX").string();
    ASSERT_NE(mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override {
    if (pid_ > 0) {  // a test failed with the launcher still running
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
    fs::remove_all(dir_);
  }

  std::string write_yaml(const std::string& text) {
    const std::string path = (dir_ / "run.yaml").string();
    std::ofstream(path) << text;
    return path;
  }

  // Starts rotorguard-launch with args, stdout and stderr into files.
  void start(const std::vector<std::string>& args) {
    std::vector<std::string> argv = {LAUNCH_BIN};
    argv.insert(argv.end(), args.begin(), args.end());
    const int out = ::open(out_path().c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    const int err = ::open(err_path().c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    ASSERT_GE(out, 0);
    ASSERT_GE(err, 0);
    process::SpawnRequest r;
    r.path = LAUNCH_BIN;
    r.argv = argv;
    r.env = process::environment_with();
    r.kill_with_parent = false;
    r.output_to = out;
    r.error_to = err;
    started_ = Clock::now();
    pid_ = process::spawn_child(r).pid;
    ::close(out);
    ::close(err);
  }

  // Waits for the launcher to exit; kills it (and fails) after timeout.
  Result wait(std::chrono::milliseconds timeout = 5000ms) {
    Result r;
    int status = 0;
    const auto deadline = Clock::now() + timeout;
    while (waitpid(pid_, &status, WNOHANG) == 0) {
      if (Clock::now() > deadline) {
        ADD_FAILURE() << "rotorguard-launch did not exit within " << timeout.count() << " ms";
        kill(pid_, SIGKILL);
        waitpid(pid_, &status, 0);
        break;
      }
      std::this_thread::sleep_for(5ms);
    }
    pid_ = -1;
    r.seconds = std::chrono::duration<double>(Clock::now() - started_).count();
    if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
    if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
    r.out = slurp(out_path());
    r.err = slurp(err_path());
    return r;
  }

  Result run(const std::string& yaml, std::chrono::milliseconds timeout = 5000ms) {
    start({write_yaml(yaml)});
    return wait(timeout);
  }

  // Waits until stdout holds n lines "[x] pid=<pid>" and returns those pids.
  std::vector<pid_t> wait_for_pids(std::size_t n, std::chrono::milliseconds timeout = 3000ms) {
    const auto deadline = Clock::now() + timeout;
    std::vector<pid_t> pids;
    do {
      pids.clear();
      const std::string out = slurp(out_path());
      static const std::regex kPid(R"(pid=(\d+))");
      for (auto it = std::sregex_iterator(out.begin(), out.end(), kPid); it != std::sregex_iterator(); ++it) {
        pids.push_back(std::stoi((*it)[1]));
      }
      if (pids.size() >= n) return pids;
      std::this_thread::sleep_for(10ms);
    } while (Clock::now() < deadline);
    ADD_FAILURE() << "only " << pids.size() << " of " << n << " pids appeared:\n" << slurp(out_path());
    return pids;
  }

  static std::string slurp(const std::string& path) {
    std::ifstream in(path);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  std::string out_path() const { return (dir_ / "out.txt").string(); }
  std::string err_path() const { return (dir_ / "err.txt").string(); }

  fs::path dir_;
  pid_t pid_ = -1;
  Clock::time_point started_;
};

// A service that runs `script` in /bin/sh.
std::string sh_service(const std::string& name, const std::string& script, const std::string& extra = "") {
  return "  - name: " + name + "\n    exec: sh\n    args: [-c, '" + script + "']\n" + extra;
}

bool contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

TEST_F(LaunchTest, EveryLineIsPrefixedWithItsService) {
  // Two services write 200 lines each as fast as they can (the run ends when both
  // are done); a last line without a newline is forwarded when the pipe closes.
  const std::string loop = "i=0; while [ $i -lt 200 ]; do echo \"line $i of $0\"; i=$((i+1)); done";
  const Result r = run("name: prefix\nservices:\n" +
                       sh_service("a", loop + "; echo to-stderr >&2; printf partial", "    ends_run: true\n") +
                       "  - name: b\n    exec: sh\n    args: [-c, '" + loop + "', b]\n    ends_run: true\n");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  std::istringstream lines(r.out);
  int a = 0, b = 0;
  const std::regex kLine(R"(\[(a|b)\] line \d+ of (sh|b))");
  for (std::string line; std::getline(lines, line);) {
    if (line == "[a] to-stderr" || line == "[a] partial") continue;
    std::smatch m;
    ASSERT_TRUE(std::regex_match(line, m, kLine)) << "mixed or unprefixed line: '" << line << "'";
    (m[1] == "a" ? a : b)++;
  }
  EXPECT_EQ(a, 200);
  EXPECT_EQ(b, 200);
  EXPECT_TRUE(contains(r.out, "[a] to-stderr\n")) << r.out;
  EXPECT_TRUE(contains(r.out, "[a] partial\n")) << r.out;
}

TEST_F(LaunchTest, InstancesGetNumberedNamesAndEnvironment) {
  const Result r = run("name: inst\nservices:\n" +
                       sh_service("w", "echo $ROTORGUARD_INSTANCE/$ROTORGUARD_INSTANCES $GREETING",
                                  "    instances: 3\n    env: {GREETING: hello}\n"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "[w.0] 0/3 hello\n")) << r.out;
  EXPECT_TRUE(contains(r.out, "[w.1] 1/3 hello\n")) << r.out;
  EXPECT_TRUE(contains(r.out, "[w.2] 2/3 hello\n")) << r.out;
  // Without ends_run, the run is over when every service has exited 0.
  EXPECT_TRUE(contains(r.err, "summary: w.0 exit 0, w.1 exit 0, w.2 exit 0 -> exit 0")) << r.err;
}

// The run's dds block reaches every service as its environment; {instance}
// and {instances} in args are each instance's share.
TEST_F(LaunchTest, DdsSettingsAndInstanceSharesReachEveryService) {
  const Result r = run("name: fleet\ndds: {domain: 17, topic_prefix: fleet-a/, profiles: config/dds/multi-host.xml}\n"
                       "services:\n" +
                       sh_service("w", "echo $ROTORGUARD_DOMAIN_ID $ROTORGUARD_TOPIC_PREFIX $FASTRTPS_DEFAULT_PROFILES_FILE $0",
                                  "    instances: 2\n") +
                       "  - name: s\n    exec: sh\n    args: [-c, 'echo share $0 of $1', '{instance}', '{instances}']\n"
                       "    instances: 2\n    env: {ROTORGUARD_DOMAIN_ID: '18'}\n");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "[w.0] 17 fleet-a/ config/dds/multi-host.xml sh\n")) << r.out;
  EXPECT_TRUE(contains(r.out, "[w.1] 17 fleet-a/ config/dds/multi-host.xml sh\n")) << r.out;
  EXPECT_TRUE(contains(r.out, "[s.0] share 0 of 2\n")) << r.out;
  EXPECT_TRUE(contains(r.out, "[s.1] share 1 of 2\n")) << r.out;

  const Result bad = run("name: fleet\ndds: {topic_prefix: 'no spaces'}\nservices:\n" + sh_service("w", "true"));
  EXPECT_EQ(bad.exit_code, 1) << bad.err;
  EXPECT_TRUE(contains(bad.err, "run.yaml:2: dds.topic_prefix: 'no spaces' is not a topic prefix")) << bad.err;
}

TEST_F(LaunchTest, EndsRunExitZeroStopsLongRunningSibling) {
  const Result r = run("name: ends\nservices:\n" + sh_service("main", "sleep 0.2; exit 0", "    ends_run: true\n") +
                       sh_service("sibling", "echo pid=$$; exec sleep 30"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_LT(r.seconds, 2.0);
  EXPECT_TRUE(contains(r.err, "main finished: the run is complete")) << r.err;
  EXPECT_TRUE(contains(r.err, "summary: main exit 0, sibling signal 15 (stopped) -> exit 0")) << r.err;
}

TEST_F(LaunchTest, FailingSiblingStopsTheOthersAndFailsTheRun) {
  const Result r = run("name: fail\nservices:\n" + sh_service("long", "echo pid=$$; exec sleep 30") +
                       sh_service("bad", "sleep 0.2; echo bye; exit 3"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_LT(r.seconds, 2.0);
  EXPECT_TRUE(contains(r.err, "fail: bad died unexpectedly (exit 3)")) << r.err;
  EXPECT_TRUE(contains(r.out, "[bad] bye\n")) << r.out;
  EXPECT_TRUE(contains(r.err, "summary: long signal 15 (stopped), bad exit 3 -> exit 2")) << r.err;
  const auto pids = wait_for_pids(1, 0ms);
  ASSERT_EQ(pids.size(), 1u);
  EXPECT_TRUE(gone(pids[0]));
}

TEST_F(LaunchTest, DeathBySignalIsUnexpected) {
  const Result r = run("name: sig\nservices:\n" + sh_service("long", "exec sleep 30") +
                       sh_service("crash", "sleep 0.1; kill -KILL $$"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(contains(r.err, "crash died unexpectedly (signal 9)")) << r.err;
}

TEST_F(LaunchTest, SigtermStopsEverything) {
  start({write_yaml("name: term\nservices:\n" + sh_service("a", "echo pid=$$; exec sleep 30") +
                    sh_service("b", "echo pid=$$; exec sleep 30"))});
  const auto pids = wait_for_pids(2);
  ASSERT_EQ(pids.size(), 2u);
  for (pid_t p : pids) EXPECT_FALSE(gone(p)) << p;
  kill(pid_, SIGTERM);
  const Result r = wait();
  EXPECT_EQ(r.exit_code, 0) << r.err;  // a requested stop is a clean end
  EXPECT_LT(r.seconds, 3.0);
  EXPECT_TRUE(contains(r.err, "stop requested; stopping 2 process(es)")) << r.err;
  for (pid_t p : pids) EXPECT_TRUE(gone(p)) << "pid " << p << " survived the launcher";
}

TEST_F(LaunchTest, SigintStopsEverythingIncludingGrandchildren) {
  // The shell's background job is in the service's process group: it goes too.
  start({write_yaml("name: int\nservices:\n" + sh_service("a", "sleep 30 & echo pid=$! pid=$$; wait"))});
  const auto pids = wait_for_pids(2);
  ASSERT_EQ(pids.size(), 2u);
  kill(pid_, SIGINT);
  const Result r = wait();
  EXPECT_EQ(r.exit_code, 0) << r.err;
  for (pid_t p : pids) EXPECT_TRUE(gone(p)) << "pid " << p << " survived the launcher";
}

TEST_F(LaunchTest, ServiceIgnoringSigtermIsKilledAfterStopTimeout) {
  // sh and its sleep both ignore SIGTERM; the group gets SIGKILL 0.3 s later.
  const Result r =
      run("name: stubborn\nstop_timeout: 0.3\nservices:\n" +
          sh_service("main", "sleep 0.2", "    ends_run: true\n") +
          sh_service("deaf", "trap \"\" TERM; sleep 30 & echo pid=$! pid=$$; wait"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_GE(r.seconds, 0.5);
  EXPECT_LT(r.seconds, 3.0);
  EXPECT_TRUE(contains(r.err, "deaf did not stop within 0.3 s of SIGTERM; sending SIGKILL")) << r.err;
  EXPECT_TRUE(contains(r.err, "deaf signal 9 (SIGKILL after stop timeout)")) << r.err;
  const auto pids = wait_for_pids(2, 0ms);
  ASSERT_EQ(pids.size(), 2u);
  for (pid_t p : pids) EXPECT_TRUE(gone(p)) << "pid " << p << " survived the launcher";
}

TEST_F(LaunchTest, UnknownExecutableIsNamedAndNothingStarts) {
  const std::string file = write_yaml("name: nope\nservices:\n" + sh_service("ok", "echo started") +
                                      "  - name: missing\n    exec: rotorguard-no-such-tool\n");
  start({file});
  const Result r = wait(3000ms);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_LT(r.seconds, 2.0);
  const std::string bin_dir = fs::path(LAUNCH_BIN).parent_path().string();
  EXPECT_TRUE(contains(r.err, file + ":7: services[1].exec: executable 'rotorguard-no-such-tool' not found in " +
                                  bin_dir + " or PATH"))
      << r.err;
  EXPECT_EQ(r.out, "");  // nothing was started
}

TEST_F(LaunchTest, ExecPathThatIsNotExecutable) {
  const std::string file = write_yaml("name: nope\nservices:\n  - name: x\n    exec: ./no/such/file\n");
  start({file});
  const Result r = wait(3000ms);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(contains(r.err, file + ":4: services[0].exec: './no/such/file' is not an executable file")) << r.err;
}

TEST_F(LaunchTest, BadKeyIsReportedWithFileAndLine) {
  const std::string file = write_yaml("name: typo\nservics:\n" + sh_service("a", "true"));
  start({file});
  const Result r = wait(3000ms);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(contains(r.err, file + ":2: servics: unknown key (did you mean 'services'?); "
                                     "allowed keys: name, stop_timeout, stop_timeout_s, run_dir, dds, services"))
      << r.err;
}

TEST_F(LaunchTest, BadValueInServiceIsReportedWithPath) {
  const std::string file =
      write_yaml("name: bad\nservices:\n" + sh_service("a", "true", "    instances: 1.5\n"));
  start({file});
  const Result r = wait(3000ms);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(contains(r.err, file + ":6: services[0].instances: expected an integer in [1, 256], got '1.5'"))
      << r.err;
}

TEST_F(LaunchTest, MissingLaunchFile) {
  const std::string file = (dir_ / "absent.yaml").string();
  start({file});
  const Result r = wait(3000ms);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(contains(r.err, file + ": cannot open: No such file or directory")) << r.err;
}

TEST_F(LaunchTest, DelayedServiceStartsLaterOrNotAtAll) {
  const Result r = run("name: delay\nservices:\n" + sh_service("main", "sleep 0.5", "    ends_run: true\n") +
                       sh_service("soon", "echo soon; exec sleep 30", "    delay: 0.2\n") +
                       sh_service("never", "echo never", "    delay_s: 60\n"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_LT(r.seconds, 2.0);
  EXPECT_TRUE(contains(r.out, "[soon] soon\n")) << r.out;
  EXPECT_FALSE(contains(r.out, "never")) << r.out;
  EXPECT_TRUE(contains(r.err, "summary: main exit 0, soon signal 15 (stopped), never not started -> exit 0"))
      << r.err;
}

TEST_F(LaunchTest, EveryEndsRunServiceMustFinish) {
  const Result r = run("name: two\nservices:\n" + sh_service("fast", "exit 0", "    ends_run: true\n") +
                       sh_service("slow", "sleep 0.4; echo done", "    ends_run: true\n") +
                       sh_service("bg", "exec sleep 30"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_GE(r.seconds, 0.4);
  EXPECT_TRUE(contains(r.out, "[slow] done\n")) << r.out;
  EXPECT_TRUE(contains(r.err, "summary: fast exit 0, slow exit 0, bg signal 15 (stopped) -> exit 0")) << r.err;
}

TEST_F(LaunchTest, HelpDocumentsSchemaAndExitStatus) {
  start({"--help"});
  const Result r = wait(3000ms);
  EXPECT_EQ(r.exit_code, 0);
  for (const char* part : {"Usage: rotorguard-launch", "ends_run", "stop_timeout", "instances", "Exit status",
                           "SIGKILL"}) {
    EXPECT_TRUE(contains(r.out, part)) << part;
  }
}

TEST_F(LaunchTest, CheckPrintsThePlanAndStartsNothing) {
  start({"--check", write_yaml("name: plan\nservices:\n" +
                               sh_service("a", "echo should-not-run", "    instances: 2\n    delay_s: 0.5\n"))});
  const Result r = wait(3000ms);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "a.0: ")) << r.out;
  EXPECT_TRUE(contains(r.out, "a.1: ")) << r.out;
  EXPECT_TRUE(contains(r.out, "[delay 0.5 s]")) << r.out;
  EXPECT_FALSE(contains(r.out, "[a.0] should-not-run")) << r.out;
}

}  // namespace

TEST_F(LaunchTest, RunDirLogAndConsole) {
  // run_dir is made at start ({time} expanded), substituted in args, log and env,
  // and exported; a `log` service writes only into its file (instances numbered);
  // a `console` service writes to the launcher's stdout unprefixed.
  const std::string yaml =
      "name: dirs\nrun_dir: " + (dir_ / "out-{time}").string() + "\nservices:\n" +
      sh_service("quiet", "echo into-log $ROTORGUARD_RUN_DIR $WHERE; echo err >&2",
                 "    log: \"{run_dir}/quiet.log\"\n    instances: 2\n    env: {WHERE: \"{run_dir}/x\"}\n") +
      "  - name: screen\n    exec: sh\n    args: [-c, 'echo on-console $0', '{run_dir}']\n    console: true\n";
  const Result r = run(yaml);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  std::vector<fs::path> made;
  for (const auto& e : fs::directory_iterator(dir_)) {
    if (e.path().filename().string().rfind("out-", 0) == 0) made.push_back(e.path());
  }
  ASSERT_EQ(made.size(), 1u);
  const std::string run_dir = made[0].string();
  EXPECT_TRUE(std::regex_match(made[0].filename().string(), std::regex(R"(out-\d{8}-\d{6})"))) << run_dir;
  for (const char* n : {"quiet.0.log", "quiet.1.log"}) {
    const std::string log = slurp((made[0] / n).string());
    EXPECT_EQ(log, "into-log " + run_dir + " " + run_dir + "/x\nerr\n") << n;
  }
  EXPECT_FALSE(contains(r.out, "into-log")) << r.out;
  EXPECT_TRUE(contains(r.out, "on-console " + run_dir + "\n")) << r.out;
  EXPECT_FALSE(contains(r.out, "[screen]")) << r.out;
  // {run_dir} without a run_dir is refused before anything starts (it would write to the root).
  const Result bad = run("name: nodir\nservices:\n" + sh_service("a", "echo hi", "    log: \"{run_dir}/a.log\"\n"));
  EXPECT_EQ(bad.exit_code, 1) << bad.err;
  EXPECT_TRUE(contains(bad.err, "a uses {run_dir}, but the launch file has no run_dir")) << bad.err;
  EXPECT_FALSE(contains(bad.out, "hi"));
}
