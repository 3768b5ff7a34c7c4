// Fuzzes the JSON Lines reader (eq/jsonl.hpp) as the tools read record and score streams:
// every document to the end, under the JSON limits, then written back as one line.

#include <cstddef>
#include <cstdint>

#include "fuzz_targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return eq::fuzz::fuzz_json_lines(data, size);
}
