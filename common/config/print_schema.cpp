#include "config/print_schema.hpp"

#include <cstdio>
#include <cstring>
#include <utility>

namespace rotorguard::config {

std::string schema_text(const std::string& binary, const std::vector<FileSchema>& files) {
  if (files.empty()) return binary + " reads no YAML configuration file: its options are its command line (--help).\n";
  std::string out;
  for (std::size_t i = 0; i < files.size(); ++i) {
    if (i) out += "\n";
    out += "== " + files[i].name + " (" + files[i].example + ")\n";
    out += files[i].schema().describe();
  }
  return out;
}

void add_print_schema(CLI::App& app, const std::string& binary, std::vector<FileSchema> files) {
  const std::string help = files.empty() ? "Say that this binary reads no YAML configuration file, and exit"
                                         : "Print the schema of every configuration file this binary reads (each "
                                           "key's kind, unit, range, default and meaning) and exit";
  app.add_flag_callback(
      "--print-schema",
      [binary, files = std::move(files)] {
        std::fputs(schema_text(binary, files).c_str(), stdout);
        std::fflush(stdout);
        throw CLI::Success();
      },
      help);
}

bool print_schema_requested(int argc, char** argv, const std::string& binary, const std::vector<FileSchema>& files) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--print-schema") == 0) {
      std::fputs(schema_text(binary, files).c_str(), stdout);
      return true;
    }
  }
  return false;
}

}  // namespace rotorguard::config
