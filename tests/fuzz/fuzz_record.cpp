// Fuzzes the transform record parser (eq/record.hpp) as eq-uncanon reads -t FILE: the text is
// parsed as one JSON document under the JSON limits, then validated as a record. A record that
// is accepted must survive the round trip to_json -> record_from_json unchanged.

#include <cstddef>
#include <cstdint>

#include "fuzz_targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return eq::fuzz::fuzz_record(data, size);
}
