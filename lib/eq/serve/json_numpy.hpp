#pragma once
// json-numpy (Crimson-Crow/json-numpy), the array encoding of OpenVLA's and OpenVLA-OFT's HTTP
// servers: an array is the JSON object
//   {"__numpy__": "<base64 of the raw bytes, C order>", "dtype": "<f4", "shape": [7]}
// (dtype as numpy's dtype descriptor; shape [] for a scalar). The decoder of json-numpy turns
// every object that has a "__numpy__" member into an array, wherever it is in a document.
//
// decode_numpy_object checks the member types, the dtype (ndarray.hpp), and that the base64
// decodes to exactly count * item size bytes, all before the data is allocated: `limit` bounds
// the data. Errors are eq::Error naming `where` (a JSON Pointer into the request or answer).

#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "eq/serve/ndarray.hpp"

namespace eq::serve {

bool is_numpy_object(const nlohmann::ordered_json& value);
NdArray decode_numpy_object(const nlohmann::ordered_json& value, std::size_t limit,
                            const std::string& where);
nlohmann::ordered_json encode_numpy_object(const NdArray& array);

// An array found in a document by unpack_numpy: where it was, and its type.
struct NumpySlot {
  nlohmann::ordered_json::json_pointer pointer;
  std::string dtype;
  std::vector<std::int64_t> shape;
};

// Replaces every json-numpy object of `document` with its values as nested JSON arrays
// (to_json), and lists where they were, outermost first.
std::vector<NumpySlot> unpack_numpy(nlohmann::ordered_json& document, std::size_t limit);
// The reverse: the values at each slot (which must still have the slot's shape) encoded as
// json-numpy objects of the slot's dtype again.
void pack_numpy(nlohmann::ordered_json& document, const std::vector<NumpySlot>& slots);

}  // namespace eq::serve
