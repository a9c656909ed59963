#include "logs/ulog_writer.hpp"

#include <stdexcept>

namespace rotorguard::logs {

UlogWriter::UlogWriter(const std::string& path, std::uint64_t start_us)
    : path_(path), out_(path, std::ios::binary | std::ios::trunc) {
  if (!out_) throw std::runtime_error(path + ": cannot write");
  // Magic "ULog", 0x01 0x12 0x35, file version 1, then the start timestamp.
  const char magic[8] = {'U', 'L', 'o', 'g', 0x01, 0x12, 0x35, 0x01};
  out_.write(magic, 8);
  std::vector<std::uint8_t> t;
  put(t, start_us);
  out_.write(reinterpret_cast<const char*>(t.data()), static_cast<std::streamsize>(t.size()));
  bytes_ = 16;
  // Flag bits: 8 compatible, 8 incompatible flag bytes, 3 appended offsets; all 0.
  message('B', std::vector<std::uint8_t>(40, 0));
}

void UlogWriter::message(char type, const std::vector<std::uint8_t>& payload) {
  if (payload.size() > 0xffff) throw std::runtime_error(path_ + ": a ULog message of " + std::to_string(payload.size()) + " bytes");
  std::vector<std::uint8_t> h;
  put(h, static_cast<std::uint16_t>(payload.size()));
  h.push_back(static_cast<std::uint8_t>(type));
  out_.write(reinterpret_cast<const char*>(h.data()), 3);
  out_.write(reinterpret_cast<const char*>(payload.data()), static_cast<std::streamsize>(payload.size()));
  bytes_ += 3 + payload.size();
}

void UlogWriter::format(const std::string& definition) { message('F', {definition.begin(), definition.end()}); }

void UlogWriter::info(const std::string& type_and_key, const std::string& value) {
  std::vector<std::uint8_t> p{static_cast<std::uint8_t>(type_and_key.size())};
  p.insert(p.end(), type_and_key.begin(), type_and_key.end());
  p.insert(p.end(), value.begin(), value.end());
  message('I', p);
}

void UlogWriter::parameter(const std::string& name, std::int32_t value) {
  const std::string key = "int32_t " + name;
  std::vector<std::uint8_t> p{static_cast<std::uint8_t>(key.size())};
  p.insert(p.end(), key.begin(), key.end());
  put(p, value);
  message('P', p);
}

void UlogWriter::parameter(const std::string& name, float value) {
  const std::string key = "float " + name;
  std::vector<std::uint8_t> p{static_cast<std::uint8_t>(key.size())};
  p.insert(p.end(), key.begin(), key.end());
  put(p, value);
  message('P', p);
}

std::uint16_t UlogWriter::subscribe(const std::string& name, std::uint8_t multi_id) {
  const std::uint16_t id = next_id_++;
  std::vector<std::uint8_t> p{multi_id};
  put(p, id);
  p.insert(p.end(), name.begin(), name.end());
  message('A', p);
  return id;
}

void UlogWriter::data(std::uint16_t id, const std::vector<std::uint8_t>& payload) {
  std::vector<std::uint8_t> p;
  p.reserve(2 + payload.size());
  put(p, id);
  p.insert(p.end(), payload.begin(), payload.end());
  message('D', p);
}

void UlogWriter::log(std::uint8_t level, std::uint64_t timestamp_us, const std::string& text) {
  std::vector<std::uint8_t> p{level};
  put(p, timestamp_us);
  p.insert(p.end(), text.begin(), text.end());
  message('L', p);
}

void UlogWriter::close() {
  out_.flush();
  if (!out_) throw std::runtime_error(path_ + ": cannot write");
  out_.close();
}

}  // namespace rotorguard::logs
