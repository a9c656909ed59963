// libFuzzer target: the model loader (model::load) on arbitrary bytes. An
// input laid out as a model file (magic, version, header length, header,
// parameter count, parameters, CRC-32) gets its CRC-32 set right, so that
// the fuzzer reaches the header's JSON and the parameter checks behind the
// checksum; one byte in 256 keeps the CRC as it came (the checksum's own
// refusal). A bad file must end in an exception that names it.
#include <zlib.h>

#include <cstdint>
#include <cstring>
#include <exception>
#include <vector>

#include "fuzz_input.hpp"
#include "model/model_file.hpp"

namespace {
template <class T>
T get(const std::vector<std::uint8_t>& b, std::size_t at) {
  T v;
  std::memcpy(&v, b.data() + at, sizeof v);
  return v;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static rotorguard::fuzz::InputFile file("model.rgm");
  std::vector<std::uint8_t> b(data, data + size);
  if (b.size() >= 32 && b[0] != 0xff) {
    const auto hlen = get<std::uint64_t>(b, 12);
    if (hlen < b.size() && 28 + hlen <= b.size()) {
      const auto count = get<std::uint64_t>(b, 20 + hlen);
      if (count < b.size() && 28 + hlen + 4 * count + 4 == b.size()) {
        const auto crc = static_cast<std::uint32_t>(
            crc32(crc32(0L, Z_NULL, 0), reinterpret_cast<const Bytef*>(b.data()), static_cast<uInt>(b.size() - 4)));
        std::memcpy(b.data() + b.size() - 4, &crc, 4);
      }
    }
  }
  try {
    rotorguard::model::load(file.write(b.data(), b.size()));
  } catch (const std::exception&) {
  }
  return 0;
}
