// libFuzzer target: the compact recording's chunk decoder (recording/chunk.hpp)
// on arbitrary bytes, as a recording from elsewhere may hold them. The first
// byte picks the stream whose shape the chunk must have; the rest is the
// blob. A bad blob must be refused with chunk::Error, never crash or allocate
// beyond its declared samples.
#include <cstdint>
#include <cstdlib>

#include "recording/chunk.hpp"
#include "recording/streams.hpp"

namespace rec = rotorguard::recording;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const auto stream = static_cast<rec::Stream>(data[0] % 4);
  const rec::detail::Shape& shape = rec::detail::shape(stream);
  rec::chunk::Columns out;
  try {
    rec::chunk::decode(data + 1, size - 1, shape.ints, shape.reals, shape.codes, out);
  } catch (const rec::chunk::Error&) {
    return 0;
  }
  // A decoded chunk is whole: every column as long as its sample count.
  for (const auto& c : out.ints)
    if (c.size() != out.samples) std::abort();
  for (const auto& c : out.reals)
    if (c.size() != out.samples) std::abort();
  for (const auto& c : out.codes)
    if (c.size() != out.samples) std::abort();
  return 0;
}
