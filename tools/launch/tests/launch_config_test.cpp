// In-process tests of the launch file loader and of the Launcher class itself
// (output into a string stream, no subprocess for the launcher).
#include "launch/launcher.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace rotorguard::launch {
namespace {

namespace fs = std::filesystem;

class LaunchConfigTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (fs::temp_directory_path() / "rg_launchcfg_XXXXXX").string();
    ASSERT_NE(mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
    file_ = (dir_ / "run.yaml").string();
  }
  void TearDown() override { fs::remove_all(dir_); }

  LaunchConfig load(const std::string& text) {
    std::ofstream(file_) << text;
    return load_launch_config(file_);
  }
  std::string error_of(const std::string& text) {
    try {
      load(text);
    } catch (const config::ConfigError& e) {
      return e.what();
    }
    return "";
  }

  fs::path dir_;
  std::string file_;
};

TEST_F(LaunchConfigTest, DefaultsAndValues) {
  const LaunchConfig c = load(
      "name: hover-demo\nservices:\n"
      "  - name: plant\n    exec: rotorguard-plant\n    args: [--config, 3]\n    ends_run: true\n"
      "  - name: ctl\n    exec: ./ctl\n    instances: 2\n    env: {A: 1, B_2: x}\n    delay: 0.5\n");
  EXPECT_EQ(c.name, "hover-demo");
  EXPECT_DOUBLE_EQ(c.stop_timeout_s, 5.0);
  ASSERT_EQ(c.services.size(), 2u);
  const ServiceConfig& plant = c.services[0];
  EXPECT_EQ(plant.name, "plant");
  EXPECT_EQ(plant.exec, "rotorguard-plant");
  EXPECT_EQ(plant.args, (std::vector<std::string>{"--config", "3"}));
  EXPECT_TRUE(plant.ends_run);
  EXPECT_EQ(plant.instances, 1);
  EXPECT_TRUE(plant.env.empty());
  EXPECT_DOUBLE_EQ(plant.delay_s, 0.0);
  EXPECT_EQ(plant.exec_origin.file, file_);
  EXPECT_EQ(plant.exec_origin.line, 4);
  EXPECT_EQ(plant.exec_origin.key, "services[0].exec");
  const ServiceConfig& ctl = c.services[1];
  EXPECT_FALSE(ctl.ends_run);
  EXPECT_EQ(ctl.instances, 2);
  using Env = std::vector<std::pair<std::string, std::string>>;
  EXPECT_EQ(ctl.env, (Env{{"A", "1"}, {"B_2", "x"}}));
  EXPECT_DOUBLE_EQ(ctl.delay_s, 0.5);
}

TEST_F(LaunchConfigTest, DuplicateServiceName) {
  EXPECT_EQ(error_of("name: r\nservices:\n  - name: a\n    exec: sh\n  - name: a\n    exec: sh\n"),
            file_ + ":5: services[1].name: duplicate service name 'a' (first at line 3)");
}

TEST_F(LaunchConfigTest, InvalidServiceName) {
  EXPECT_EQ(error_of("name: r\nservices:\n  - name: my plant\n    exec: sh\n"),
            file_ + ":3: services[0].name: 'my plant' is not a valid service name (letters, digits, '_' and '-'; "
                    "'.' is reserved for instances)");
}

TEST_F(LaunchConfigTest, BadEnvironment) {
  EXPECT_EQ(error_of("name: r\nservices:\n  - name: a\n    exec: sh\n    env: {1BAD: x}\n"),
            file_ + ":5: services[0].env: '1BAD' is not a valid environment variable name");
  EXPECT_EQ(error_of("name: r\nservices:\n  - name: a\n    exec: sh\n    env:\n      K: [1, 2]\n"),
            file_ + ":6: services[0].env.K: expected a string, number or bool, got a list or map");
  EXPECT_EQ(error_of("name: r\nservices:\n  - name: a\n    exec: sh\n    env: [A]\n"),
            file_ + ":5: services[0].env: expected a map of NAME: value, got a list or scalar");
}

// Units live in the schema, not in a key's name: stop_timeout and delay are
// the keys; their old names (stop_timeout_s, delay_s) are still read alone,
// and both at once is an error that names the old one.
TEST_F(LaunchConfigTest, RenamedKeysAreStillReadUnderTheirOldNames) {
  const LaunchConfig c =
      load("name: r\nstop_timeout_s: 7\nservices:\n  - {name: a, exec: sh, delay_s: 1.5}\n  - {name: b, exec: sh, delay: 2}\n");
  EXPECT_DOUBLE_EQ(c.stop_timeout_s, 7.0);
  EXPECT_DOUBLE_EQ(c.services.at(0).delay_s, 1.5);
  EXPECT_DOUBLE_EQ(c.services.at(1).delay_s, 2.0);
  EXPECT_EQ(error_of("name: r\nstop_timeout: 3\nstop_timeout_s: 7\nservices:\n  - {name: a, exec: sh}\n"),
            file_ + ":3: stop_timeout_s: give stop_timeout alone (its new name)");
  EXPECT_EQ(error_of("name: r\nservices:\n  - {name: a, exec: sh, delay: 1,\n     delay_s: 2}\n"),
            file_ + ":4: services[0].delay_s: give delay alone (its new name)");
}

TEST_F(LaunchConfigTest, SchemaErrors) {
  EXPECT_EQ(error_of("name: r\nservices: []\n"),
            file_ + ":2: services: expected a list of between 1 and 256 entries, got 0");
  EXPECT_EQ(error_of("name: r\nservices:\n  - name: a\n"),
            file_ + ":3: services[0].exec: missing required key (expected a string)");
  EXPECT_EQ(error_of("name: r\nstop_timeout: -1\nservices:\n  - {name: a, exec: sh}\n"),
            file_ + ":2: stop_timeout: -1 is out of range [0, 600] s");
  EXPECT_EQ(error_of("name: r\nservices:\n  - {name: a, exec: sh, ends_run: yes}\n"),
            file_ + ":3: services[0].ends_run: expected true or false, got 'yes'");
}

TEST_F(LaunchConfigTest, ShippedExampleIsValid) {
  const fs::path example = fs::path(ROTORGUARD_SOURCE_DIR) / "config/launch/hover-demo.yaml";
  const LaunchConfig c = load_launch_config(example.string());
  EXPECT_EQ(c.name, "hover-demo");
  EXPECT_FALSE(c.services.empty());
}

// --- Launcher in-process ---------------------------------------------------------

ServiceConfig sh(const std::string& name, const std::string& script, bool ends_run = false) {
  ServiceConfig s;
  s.name = name;
  s.exec = "sh";
  s.args = {"-c", script};
  s.ends_run = ends_run;
  return s;
}

TEST(LauncherTest, UnknownExecutableThrowsBeforeStarting) {
  LaunchConfig c;
  c.services = {sh("a", "true"), ServiceConfig{}};
  c.services[1].name = "b";
  c.services[1].exec = "rotorguard-no-such-tool";
  try {
    Launcher l(c, {});
    FAIL() << "no error";
  } catch (const config::ConfigError& e) {
    EXPECT_STREQ(e.what(), "<launch config>: services.b.exec: executable 'rotorguard-no-such-tool' not found in PATH");
  }
}

TEST(LauncherTest, DuplicateExpandedNamesRejected) {
  LaunchConfig c;
  c.services = {sh("a", "true"), sh("a", "true")};
  EXPECT_THROW(Launcher(c, {}), std::invalid_argument);
}

TEST(LauncherTest, RunsToCompletionInProcess) {
  LaunchConfig c;
  c.name = "inproc";
  c.stop_timeout_s = 0.5;
  c.services = {sh("main", "echo hello; echo world >&2", true), sh("bg", "exec sleep 30")};
  c.services[1].instances = 2;
  std::ostringstream out;
  LaunchOptions opts;
  opts.output = &out;
  opts.reap_orphans = false;  // leave this test process's other children alone
  Launcher launcher(c, opts);
  EXPECT_NE(launcher.plan().find("bg.1: "), std::string::npos) << launcher.plan();
  EXPECT_EQ(launcher.run([] { return false; }), kExitOk);
  EXPECT_NE(out.str().find("[main] hello\n"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("[main] world\n"), std::string::npos) << out.str();
  const auto outcomes = launcher.outcomes();
  ASSERT_EQ(outcomes.size(), 3u);
  EXPECT_EQ(outcomes[0].text(), "exit 0");
  EXPECT_EQ(outcomes[1].name, "bg.0");
  EXPECT_EQ(outcomes[1].text(), "signal 15 (stopped)");
  EXPECT_EQ(launcher.summary(), "main exit 0, bg.0 signal 15 (stopped), bg.1 signal 15 (stopped)");
  EXPECT_THROW((void)launcher.run([] { return false; }), std::logic_error);
}

TEST(LauncherTest, StopRequestEndsTheRunCleanly) {
  LaunchConfig c;
  c.services = {sh("a", "exec sleep 30")};
  std::ostringstream out;
  LaunchOptions opts;
  opts.output = &out;
  opts.reap_orphans = false;
  Launcher launcher(c, opts);
  int polls = 0;
  EXPECT_EQ(launcher.run([&] { return ++polls > 3; }), kExitOk);
  EXPECT_EQ(launcher.outcomes()[0].text(), "signal 15 (stopped)");
}

TEST(LauncherTest, FailureExitCode) {
  LaunchConfig c;
  c.services = {sh("a", "exit 4"), sh("b", "exec sleep 30")};
  std::ostringstream out;
  LaunchOptions opts;
  opts.output = &out;
  opts.reap_orphans = false;
  Launcher launcher(c, opts);
  EXPECT_EQ(launcher.run([] { return false; }), kExitServiceFailed);
  EXPECT_EQ(launcher.summary(), "a exit 4, b signal 15 (stopped)");
}

}  // namespace
}  // namespace rotorguard::launch
