// libFuzzer target: the fault injector's scenario loader on arbitrary text.
#include <cstdint>
#include <exception>

#include "scenario/scenario.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static rotorguard::fuzz::InputFile file("scenario.yaml");
  try {
    rotorguard::scenario::load_scenario(file.write(data, size));
  } catch (const std::exception&) {
  }
  return 0;
}
