// Value formatting (CSV, ARFF) and the output file.
#include <cerrno>
#include <charconv>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <system_error>
#include <utility>

#include "export/detail.hpp"

namespace rotorguard::exporter {
namespace detail {

void append_number(std::string& out, double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

void append_integer(std::string& out, std::int64_t v) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

void append_csv_field(std::string& out, std::string_view s) {
  if (s.find_first_of(",\"\r\n") == std::string_view::npos) {
    out.append(s);
    return;
  }
  out.push_back('"');
  for (char c : s) {
    if (c == '"') out.push_back('"');
    out.push_back(c);
  }
  out.push_back('"');
}

namespace {
// weka.core.Utils.backQuoteChars(): the characters ARFF escapes with a backslash.
constexpr std::pair<char, std::string_view> kArffEscapes[] = {
    {'\\', "\\\\"}, {'\'', "\\'"}, {'"', "\\\""}, {'%', "\\%"},
    {'\t', "\\t"}, {'\r', "\\r"}, {'\n', "\\n"}, {'\x1e', "\\u001E"}};

const std::string_view* arff_escape(char c) {
  for (const auto& [ch, escape] : kArffEscapes) {
    if (ch == c) return &escape;
  }
  return nullptr;
}
}  // namespace

void append_arff_quoted(std::string& out, std::string_view s) {
  // weka.core.Utils.quote(): a character it escapes forces quotes, as do a space,
  // , { } and the values "" and "?".
  bool quote = s.empty() || s == "?" || s.find_first_of(" ,{}") != std::string_view::npos;
  for (char c : s) quote = quote || arff_escape(c);
  if (!quote) {
    out.append(s);
    return;
  }
  out.push_back('\'');
  for (char c : s) {
    if (const std::string_view* escape = arff_escape(c)) out.append(*escape);
    else out.push_back(c);
  }
  out.push_back('\'');
}

OutputFile::OutputFile(std::string path) : path_(std::move(path)), tmp_(path_ + ".tmp") {
  std::error_code ec;
  if (std::filesystem::is_directory(path_, ec)) {
    throw std::runtime_error("cannot write '" + path_ + "': it is a directory");
  }
  file_ = std::fopen(tmp_.c_str(), "wb");
  if (!file_) {
    throw std::runtime_error("cannot write '" + path_ + "': cannot create '" + tmp_ + "': " + std::strerror(errno));
  }
  buf_.reserve(kFlushAt + (64 << 10));
}

OutputFile::~OutputFile() {
  if (!file_) return;
  std::fclose(file_);
  std::remove(tmp_.c_str());
}

void OutputFile::flush() {
  if (!buf_.empty() && std::fwrite(buf_.data(), 1, buf_.size(), file_) != buf_.size()) {
    fail(std::strerror(errno));
  }
  buf_.clear();
}

void OutputFile::fail(const std::string& what) {
  std::fclose(file_);
  file_ = nullptr;
  std::remove(tmp_.c_str());
  throw std::runtime_error("cannot write '" + path_ + "' (via '" + tmp_ + "'): " + what);
}

void OutputFile::commit() {
  flush();
  if (std::fflush(file_) != 0) fail(std::strerror(errno));
  const int rc = std::fclose(file_);
  file_ = nullptr;
  if (rc != 0) {
    std::remove(tmp_.c_str());
    throw std::runtime_error("cannot write '" + path_ + "' (via '" + tmp_ + "'): " + std::strerror(errno));
  }
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0) {
    const std::string err = std::strerror(errno);
    std::remove(tmp_.c_str());
    throw std::runtime_error("cannot write '" + path_ + "': rename from '" + tmp_ + "' failed: " + err);
  }
}

}  // namespace detail

std::string format_number(double v) {
  std::string s;
  detail::append_number(s, v);
  return s;
}

std::string csv_field(const std::string& s) {
  std::string out;
  detail::append_csv_field(out, s);
  return out;
}

std::string arff_quote(const std::string& s) {
  std::string out;
  detail::append_arff_quoted(out, s);
  return out;
}

}  // namespace rotorguard::exporter
