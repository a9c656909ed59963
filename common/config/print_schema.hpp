// --print-schema for every binary: the configuration files it reads, each with
// the schema that validates it (schema.hpp), which is also the one place its
// keys, kinds, units, ranges, defaults and meanings are declared. A binary
// that reads none says so. docs/config-reference.md is every binary's output
// (tools/config_reference.sh); a test fails when it is stale.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <vector>

#include "config/schema.hpp"

namespace rotorguard::config {

// One kind of configuration file a binary reads.
struct FileSchema {
  std::string name;     // "plant file"
  std::string example;  // "config/plants/*.yaml", or how the binary is given it ("--scenario FILE")
  std::function<Schema()> schema;
};

// The text --print-schema prints: for each file, a heading line
// "== <name> (<example>)" and its schema's table; or "<binary> reads no
// configuration file." when there is none.
std::string schema_text(const std::string& binary, const std::vector<FileSchema>& files);

// Adds the flag --print-schema to `app`: it prints schema_text() and ends the
// parse as --help does (exit status 0), before any required option is asked for.
void add_print_schema(CLI::App& app, const std::string& binary, std::vector<FileSchema> files);

// For a main without CLI11 (Google Benchmark's): true, after printing, when
// argv holds --print-schema.
bool print_schema_requested(int argc, char** argv, const std::string& binary, const std::vector<FileSchema>& files);

}  // namespace rotorguard::config
