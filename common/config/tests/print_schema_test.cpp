// --print-schema: every file a binary reads with its schema's table, or the
// plain statement that it reads none; the flag ends the parse with status 0
// before the binary's required options are asked for.
#include <gtest/gtest.h>

#include "config/print_schema.hpp"

namespace rotorguard::config {
namespace {

Schema tiny() {
  return Schema::Map("a tiny file")
      .required("name", Schema::String("what it is called"))
      .optional("mass", Schema::Number("kg", 0.1, 50, "all up"), YAML::Node(1.5));
}

TEST(PrintSchema, NamesEachFileAndPrintsItsKeysUnitsRangesAndDefaults) {
  const std::string text = schema_text("rotorguard-x", {{"tiny file", "config/tiny/*.yaml", tiny}, {"again", "--again FILE", tiny}});
  EXPECT_EQ(text.rfind("== tiny file (config/tiny/*.yaml)\n", 0), 0u) << text;
  EXPECT_NE(text.find("\n== again (--again FILE)\n"), std::string::npos) << text;
  EXPECT_NE(text.find("a tiny file"), std::string::npos) << text;
  EXPECT_NE(text.find("mass"), std::string::npos) << text;
  EXPECT_NE(text.find("kg"), std::string::npos) << text;
  EXPECT_NE(text.find("[0.1, 50]"), std::string::npos) << text;
  EXPECT_NE(text.find("required"), std::string::npos) << text;
  EXPECT_EQ(schema_text("rotorguard-y", {}), "rotorguard-y reads no YAML configuration file: its options are its command line (--help).\n");
}

TEST(PrintSchema, TheFlagEndsTheParseLikeHelpBeforeRequiredOptions) {
  CLI::App app{"test"};
  std::string must;
  app.add_option("--must", must, "required")->required();
  add_print_schema(app, "rotorguard-x", {{"tiny file", "x.yaml", tiny}});
  testing::internal::CaptureStdout();
  int code = -1;
  try {
    app.parse(std::vector<std::string>{"--print-schema"});
  } catch (const CLI::ParseError& e) {
    code = e.get_exit_code();
    EXPECT_EQ(std::string(e.get_name()), "Success");
  }
  const std::string out = testing::internal::GetCapturedStdout();
  EXPECT_EQ(code, 0);
  EXPECT_NE(out.find("== tiny file (x.yaml)"), std::string::npos) << out;
  // Without it, the required option is asked for as before.
  CLI::App plain{"test"};
  plain.add_option("--must", must, "required")->required();
  add_print_schema(plain, "rotorguard-x", {});
  EXPECT_THROW(plain.parse(std::vector<std::string>{}), CLI::RequiredError);
}

}  // namespace
}  // namespace rotorguard::config
