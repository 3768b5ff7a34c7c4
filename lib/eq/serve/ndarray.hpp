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
//   to_image / from_image an 8-bit image H x W (grey), H x W x C or C x H x W (channel-first,
//                         as openpi's ALOHA cameras), C in 1..4, in the array's channel order
//                         (RGB for the field's cameras), and back in the same layout.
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
// The same, 0 for a dtype the proxy does not handle; numpy's spellings of uint8 count as 1.
std::size_t dtype_item_size_or_zero(const std::string& dtype);
// The number of elements of `shape` times `item_size`, checked against overflow and against
// `limit` bytes before anything is allocated; throws eq::Error naming the shape.
std::size_t array_bytes(const std::vector<std::int64_t>& shape, std::size_t item_size,
                        std::size_t limit);

nlohmann::ordered_json to_json(const NdArray& array);
// Throws eq::Error when `value` does not have `shape` (naming `where`) or a value does not fit.
NdArray from_json(const nlohmann::ordered_json& value, const std::string& dtype,
                  const std::vector<std::int64_t>& shape, const std::string& where);

// How an image array holds its pixels: rows, columns, channels (H x W x C), or channels first
// (C x H x W); `detect` tells them apart by the axis of 1 to 4 entries, and refuses a shape
// where both the first and the last axis could be the channels (3 x 4 x 3).
enum class ImageLayout { detect, hwc, chw };
std::string layout_name(ImageLayout layout);  // "hwc", "chw", "detect"

struct ImageArray {
  cv::Mat image;                          // H x W, C channels
  ImageLayout layout = ImageLayout::hwc;  // as the array held it (hwc for a grey H x W)
  bool channel_axis = false;              // the array had a channel axis ([H, W, 1])
};

// numpy's spellings of uint8: "|u1" (json-numpy's and dtype.str), "<u1", "u1", "uint8", "B", ...
bool is_uint8_dtype(const std::string& dtype);
// float32 ("<f4", "=f4", "|f4"): numbers stored in it are rounded to single precision.
bool is_float32_dtype(const std::string& dtype);
// Throws eq::Error naming `where` unless the array is an 8-bit image of the layout (see above).
ImageArray to_image(const NdArray& array, ImageLayout layout, const std::string& where);
// The shape is [H, W, C] (or [C, H, W] for chw), or [H, W] for one channel unless
// `channel_axis` asks for the axis.
NdArray from_image(const cv::Mat& image, ImageLayout layout, bool channel_axis);

}  // namespace eq::serve
