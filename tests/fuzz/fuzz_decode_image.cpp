// Fuzzes the image decoders as the tools call them on a file argument (eq::io::decode_image:
// PNG, JPEG, PNM, PAM, PFM from memory). A decoded image is re-encoded in the format it came
// in (when that format can hold it) and decoded again: lossless formats must give the same
// pixels back, which checks the decoders against the encoders on inputs nobody wrote.

#include <cstddef>
#include <cstdint>

#include "fuzz_targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return eq::fuzz::fuzz_decode_image(data, size);
}
