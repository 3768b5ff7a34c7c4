#pragma once
// msgpack-numpy, the encoding of openpi's websocket policy server
// (packages/openpi-client/src/openpi_client/msgpack_numpy.py): msgpack maps, with an array as the
// map {b"__ndarray__": true, b"data": <bin: the raw bytes, C order>, b"dtype": "<f4",
// b"shape": [50, 7]} (keys as msgpack bin, the dtype as numpy's dtype.str) and a numpy scalar as
// {b"__npgeneric__": true, b"data": <the number>, b"dtype": "<f4"}.
//
// A MsgpackDocument holds one unpacked message. to_json() gives the action layer's view of it:
// maps with string keys (str or bin keys read as text), arrays and scalars as numbers, strings as
// strings, other bin values as null. repack() writes the message again with the values of a
// (mapped) JSON view: each array and number takes the new value at its place in the original's
// dtype and msgpack type (float32 stays float32); everything else is copied as it was. Errors
// are eq::Error naming the JSON Pointer of the bad value.

#include <cstddef>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "eq/serve/member_path.hpp"
#include "eq/serve/ndarray.hpp"

namespace eq::serve {

class MsgpackDocument {
 public:
  // Unpacks `bytes`; throws eq::Error when they are not one whole msgpack value, or hold an
  // array or string of more than `limit` bytes.
  MsgpackDocument(std::string_view bytes, std::size_t limit);
  ~MsgpackDocument();
  MsgpackDocument(MsgpackDocument&&) noexcept;
  MsgpackDocument& operator=(MsgpackDocument&&) noexcept;

  bool is_map() const;
  // The whole message is one msgpack-numpy array (vLLM-Omni answers a bare chunk).
  bool is_array() const;
  // The value at `path` (member_path.hpp: keys into nested maps, str or bin keys): whether it
  // is there, and whether it is a msgpack-numpy array.
  bool has(const MemberPath& path) const;
  bool has_array(const MemberPath& path) const;
  // The array at `path`; throws eq::Error unless it is one.
  NdArray array(const MemberPath& path) const;
  // The string at `path`, or empty when there is none or it is not a string.
  std::optional<std::string> string(const MemberPath& path) const;
  // The JSON Pointers of the arrays that could be images (uint8, 2 or 3 axes), in order.
  std::vector<std::string> image_pointers() const;
  // The JSON Pointers (of to_json()'s view) of the values held in single precision: float32
  // arrays and numpy scalars, msgpack float32 numbers; in order, none inside another.
  std::vector<std::string> float32_pointers() const;

  nlohmann::ordered_json to_json() const;
  // The message with the values at the paths of `replaced` (arrays) in place of the originals.
  std::string pack_with(const std::vector<std::pair<MemberPath, NdArray>>& replaced) const;
  // The message with every array and number taken from `values` (see above).
  std::string repack(const nlohmann::ordered_json& values) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> m_impl;
};

}  // namespace eq::serve
