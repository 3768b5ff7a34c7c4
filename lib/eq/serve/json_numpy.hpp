#pragma once
// json-numpy (Crimson-Crow/json-numpy), the array encoding of OpenVLA's and OpenVLA-OFT's HTTP
// servers: an array is the JSON object
//   {"__numpy__": "<base64 of the raw bytes, C order>", "dtype": "<f4", "shape": [7]}
// (dtype as numpy's dtype descriptor; shape [] for a scalar). The decoder of json-numpy turns
// every object that has a "__numpy__" member into an array, wherever it is in a document.
//
// decode_numpy_object decodes as json-numpy's object_hook does (json_numpy 2.1.0: base64.
// b64decode, which skips characters outside the alphabet; numpy.lib.format.descr_to_dtype;
// numpy.frombuffer; reshape, or element 0 for an empty shape) and checks the member types, the
// dtype (ndarray.hpp) and the data's size against the shape before the data is allocated:
// `limit` bounds the data. An object json-numpy itself cannot decode (the data is not base64 of
// a whole number of items of the shape, "__numpy__", "dtype" or "shape" missing or of the wrong
// type, a dtype numpy does not know) throws NumpyDecodeError: the servers' FastAPI fails there,
// before their handler, and answers 400. An array that decodes but of a dtype the proxy does not
// handle (numpy's complex, strings, big-endian, ...) throws eq::Error. Both name `where` (a JSON
// Pointer into the request or answer).

#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "eq/error.hpp"
#include "eq/serve/ndarray.hpp"

namespace eq::serve {

class NumpyDecodeError : public Error {
 public:
  using Error::Error;
};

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
