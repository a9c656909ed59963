// libFuzzer target: the ArduPilot DataFlash reader (logs::parse_dataflash) on
// arbitrary bytes. Inputs get a message header (a3 95) at the start unless
// one byte in 64 keeps what came (the refusal of a foreign file), so that the
// fuzzer works on the FMT definitions and messages behind it. A bad file must
// end in a LogError or in a read with its problems told; anything else (a
// crash, a sanitizer report, a hang) is a finding.
#include <cstdint>
#include <exception>
#include <vector>

#include "logs/dataflash.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<std::uint8_t> b(data, data + size);
  if (b.size() >= 3 && (b[2] & 0x3f) != 0x3f) b[0] = 0xa3, b[1] = 0x95;
  try {
    const rotorguard::logs::Dataflash d = rotorguard::logs::parse_dataflash(b.data(), b.size(), "fuzz.bin");
    // Touch every message's every column, as the importer does.
    double sum = 0.0;
    for (const auto& [name, s] : d.series)
      for (std::size_t i = 0; i < s.count(); ++i)
        for (std::size_t c = 0; c < s.format->columns.size(); ++c) {
          sum += s.value(i, static_cast<int>(c)) + double(s.text(i, static_cast<int>(c)).size());
          if (s.format->format[c] == 'a') sum += s.element(i, static_cast<int>(c), 31);
        }
    (void)sum;
  } catch (const std::exception&) {
    // refused with a message: what a bad file must get
  }
  return 0;
}
