// Fuzzes the frame-stream reader (eq/io/frame_reader.hpp) as every tool reads its input: a
// stream of concatenated PNG, PNM, PAM and PFM frames (or one JPEG), frame by frame to the end.
// Invariants checked: every frame is a non-empty image of a supported type within the pixel
// limit, and frames_read() counts the frames returned.

#include <cstddef>
#include <cstdint>

#include "fuzz_targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return eq::fuzz::fuzz_frame_reader(data, size);
}
