// What the fuzz targets share: the input as a file, for loaders that read one
// (config and scenario YAML, model files), in this process's own temporary
// directory, removed at exit.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace rotorguard::fuzz {

class InputFile {
 public:
  explicit InputFile(const std::string& name) {
    char dir[] = "/tmp/rotorguard-fuzz-XXXXXX";
    if (!::mkdtemp(dir)) std::abort();
    dir_ = dir;
    path_ = dir_ + "/" + name;
  }
  ~InputFile() {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  // Replaces the file's content; returns its path.
  const std::string& write(const std::uint8_t* data, std::size_t size) {
    std::ofstream out(path_, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    return path_;
  }
  const std::string& path() const noexcept { return path_; }

 private:
  std::string dir_, path_;
};

}  // namespace rotorguard::fuzz
