// libFuzzer target: rotorguard-import's readers of text a user brings: the
// CSV of IMU rows (with the default column map, or one that reads motors and
// FLU) and the labels YAML. The first byte picks which, the rest is the file.
// A bad file must end in an exception that names it (file:line); anything
// else (a crash, a sanitizer report, a hang) is a finding.
#include <cstdint>
#include <exception>

#include "fuzz_input.hpp"
#include "import/import.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static rotorguard::fuzz::InputFile file("import.input");
  static const rotorguard::import::CsvMap plain{};
  static const rotorguard::import::CsvMap full = rotorguard::import::parse_csv_map(
      "time=t,time_unit=us,frame=flu,motor_1=m1,motor_2=m2,motor_3=m3,motor_4=m4");
  if (size < 1) return 0;
  const std::string& path = file.write(data + 1, size - 1);
  try {
    switch (data[0] % 3) {
      case 0: (void)rotorguard::import::from_csv(path, plain); break;
      case 1: (void)rotorguard::import::from_csv(path, full); break;
      default: (void)rotorguard::import::load_labels(path); break;
    }
  } catch (const std::exception&) {
    // refused with a message: what a bad file must get
  }
  return 0;
}
