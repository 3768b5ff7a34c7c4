// Fuzzes the action layer as eq-uncanon uses it: an action schema (-s, schema.hpp) or a list
// of field shorthands (-f, shorthand.hpp), and an action mapped through it.
//
// Input layout: the first byte picks the mode; the rest is split at the first newline into a
// schema part and an action part (one JSON document).
//   mode even: the schema part is a schema document
//   mode odd:  the schema part is shorthands, one per tab-separated item
// An accepted schema must write itself out (to_json) as a schema that reads back the same; an
// action it maps under the identity must compare to itself at distance 0 field by field.

#include <cstddef>
#include <cstdint>

#include "fuzz_targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return eq::fuzz::fuzz_action_schema(data, size);
}
