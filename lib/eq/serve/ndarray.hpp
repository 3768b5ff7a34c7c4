#pragma once
// A numpy array as the policy-server protocols carry it: a dtype, a shape and the raw bytes in
// C order (json-numpy: json_numpy.hpp; msgpack-numpy: msgpack_numpy.hpp).
//
// dtype is numpy's type string (`dtype.str`): a byte order ('<' little-endian, '|' not
// applicable, '=' native; '>' big-endian is refused) followed by a kind and an item size:
// b1 (bool), u1 u2 u4 u8, i1 i2 i4 i8, f4 f8. Other kinds (complex, strings, objects,
// structured) are refused with eq::Error naming the dtype.
//
// Conversions:
//   to_json / from_json   the array as nested JSON arrays of numbers (the action layer's form),
//                         and back into the same dtype and shape; numbers are converted with a
//                         C++ cast (float64 -> float32 rounds to nearest), a value outside an
//                         integer dtype's range or a non-finite value for an integer is an
//                         eq::Error;
//   to_image / from_image an 8-bit image H x W (grey) or H x W x C, C in 1..4, in the array's
//                         channel order (RGB for the field's cameras), and back.

#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace eq::serve {

struct NdArray {
  std::string dtype;                // "|u1", "<f4", ...
  std::vector<std::int64_t> shape;  // [] for a scalar
  std::string data;                 // count() * item_size() bytes, C order

  // The number of elements (1 for a scalar); throws eq::Error for a negative or huge shape.
  std::size_t count() const;
};

// The item size of a dtype string, or throws eq::Error "unsupported dtype 'X'".
std::size_t dtype_item_size(const std::string& dtype);
// The number of elements of `shape` times `item_size`, checked against overflow and against
// `limit` bytes before anything is allocated; throws eq::Error naming the shape.
std::size_t array_bytes(const std::vector<std::int64_t>& shape, std::size_t item_size,
                        std::size_t limit);

nlohmann::ordered_json to_json(const NdArray& array);
// Throws eq::Error when `value` does not have `shape` (naming `where`) or a value does not fit.
NdArray from_json(const nlohmann::ordered_json& value, const std::string& dtype,
                  const std::vector<std::int64_t>& shape, const std::string& where);

// Throws eq::Error naming `where` unless the array is an 8-bit image (see above).
cv::Mat to_image(const NdArray& array, const std::string& where);
// The shape is [H, W, C], or [H, W] for one channel unless `channel_axis` asks for [H, W, 1].
NdArray from_image(const cv::Mat& image, bool channel_axis);

}  // namespace eq::serve
