// libFuzzer target: the PX4 ULog reader (logs::parse_ulog) on arbitrary bytes.
// Inputs that do not start with ULog's magic get it (and one byte in 64 keeps
// what came, for the refusal of a foreign file), so that the fuzzer works on
// the messages behind it. A bad file must end in a LogError or in a read with
// its problems told; anything else (a crash, a sanitizer report, a hang, an
// allocation out of proportion to the input) is a finding.
#include <cstdint>
#include <cstring>
#include <exception>
#include <vector>

#include "logs/ulog.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::uint8_t kMagic[7] = {0x55, 0x4c, 0x6f, 0x67, 0x01, 0x12, 0x35};
  std::vector<std::uint8_t> b(data, data + size);
  if (b.size() >= 16 && (b[0] & 0x3f) != 0x3f) std::memcpy(b.data(), kMagic, sizeof kMagic);
  try {
    const rotorguard::logs::Ulog u = rotorguard::logs::parse_ulog(b.data(), b.size(), "fuzz.ulg");
    // Touch every sample's every field, as the importer does.
    double sum = 0.0;
    for (const auto& t : u.topics)
      for (std::size_t i = 0; i < t.count(); ++i)
        for (const auto& f : t.format->fields) sum += t.value(i, f);
    (void)sum;
  } catch (const std::exception&) {
    // refused with a message: what a bad file must get
  }
  return 0;
}
