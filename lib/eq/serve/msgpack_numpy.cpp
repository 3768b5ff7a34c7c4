#include "eq/serve/msgpack_numpy.hpp"

#include <msgpack.hpp>

#include <algorithm>

#include "eq/error.hpp"

namespace eq::serve {
namespace {

using OJson = nlohmann::ordered_json;
using Packer = msgpack::packer<msgpack::sbuffer>;

bool mp_is_text(const msgpack::object& o) {
  return o.type == msgpack::type::STR || o.type == msgpack::type::BIN;
}

std::string mp_text(const msgpack::object& o) {
  return o.type == msgpack::type::STR ? std::string(o.via.str.ptr, o.via.str.size)
                                      : std::string(o.via.bin.ptr, o.via.bin.size);
}

const msgpack::object* mp_member(const msgpack::object& map, const std::string& key) {
  if (map.type != msgpack::type::MAP)
    return nullptr;
  for (std::uint32_t i = 0; i < map.via.map.size; ++i) {
    const auto& kv = map.via.map.ptr[i];
    if (mp_is_text(kv.key) && mp_text(kv.key) == key)
      return &kv.val;
  }
  return nullptr;
}

bool mp_is_ndarray(const msgpack::object& o) {
  return mp_member(o, "__ndarray__") != nullptr;
}
bool mp_is_npgeneric(const msgpack::object& o) {
  return mp_member(o, "__npgeneric__") != nullptr;
}

NdArray mp_ndarray(const msgpack::object& o, const std::string& where) {
  const msgpack::object* data = mp_member(o, "data");
  const msgpack::object* dtype = mp_member(o, "dtype");
  const msgpack::object* shape = mp_member(o, "shape");
  if (!data || data->type != msgpack::type::BIN) {
    throw Error(where + ": a msgpack-numpy array needs \"data\": bytes");
  }
  if (!dtype || !mp_is_text(*dtype)) {
    throw Error(where + ": a msgpack-numpy array needs \"dtype\": a string");
  }
  if (!shape || shape->type != msgpack::type::ARRAY) {
    throw Error(where + ": a msgpack-numpy array needs \"shape\": an array of sizes");
  }
  NdArray array;
  array.dtype = mp_text(*dtype);
  for (std::uint32_t i = 0; i < shape->via.array.size; ++i) {
    const auto& n = shape->via.array.ptr[i];
    if (n.type != msgpack::type::POSITIVE_INTEGER) {
      throw Error(where + ": \"shape\" must hold sizes");
    }
    array.shape.push_back(static_cast<std::int64_t>(n.via.u64));
  }
  const std::size_t bytes =
      array_bytes(array.shape, dtype_item_size(array.dtype), data->via.bin.size);
  if (bytes != data->via.bin.size) {
    throw Error(where + ": " + std::to_string(data->via.bin.size) +
                " bytes of data for a shape and dtype of " + std::to_string(bytes) + " bytes");
  }
  array.data.assign(data->via.bin.ptr, data->via.bin.size);
  return array;
}

OJson mp_scalar_json(const msgpack::object& o) {
  switch (o.type) {
    case msgpack::type::NIL:
      return nullptr;
    case msgpack::type::BOOLEAN:
      return o.via.boolean;
    case msgpack::type::POSITIVE_INTEGER:
      return o.via.u64;
    case msgpack::type::NEGATIVE_INTEGER:
      return o.via.i64;
    case msgpack::type::FLOAT32:
    case msgpack::type::FLOAT64:
      return o.via.f64;
    case msgpack::type::STR:
      return std::string(o.via.str.ptr, o.via.str.size);
    default:
      return nullptr;  // bin, ext: no JSON form; repacked as they were
  }
}

OJson mp_to_json(const msgpack::object& o, const std::string& where) {
  if (mp_is_ndarray(o))
    return to_json(mp_ndarray(o, where));
  if (mp_is_npgeneric(o)) {
    const msgpack::object* data = mp_member(o, "data");
    return data ? mp_scalar_json(*data) : OJson(nullptr);
  }
  if (o.type == msgpack::type::MAP) {
    OJson map = OJson::object();
    for (std::uint32_t i = 0; i < o.via.map.size; ++i) {
      const auto& kv = o.via.map.ptr[i];
      const std::string key = mp_is_text(kv.key) ? mp_text(kv.key) : std::to_string(i);
      map[key] = mp_to_json(kv.val, where + "/" + key);
    }
    return map;
  }
  if (o.type == msgpack::type::ARRAY) {
    OJson list = OJson::array();
    for (std::uint32_t i = 0; i < o.via.array.size; ++i) {
      list.push_back(mp_to_json(o.via.array.ptr[i], where + "/" + std::to_string(i)));
    }
    return list;
  }
  return mp_scalar_json(o);
}

void mp_pack_text_key(Packer& pk, const std::string& key) {
  pk.pack_bin(static_cast<std::uint32_t>(key.size()));
  pk.pack_bin_body(key.data(), static_cast<std::uint32_t>(key.size()));
}

void mp_pack_ndarray(Packer& pk, const NdArray& a) {
  pk.pack_map(4);
  mp_pack_text_key(pk, "__ndarray__");
  pk.pack_true();
  mp_pack_text_key(pk, "data");
  pk.pack_bin(static_cast<std::uint32_t>(a.data.size()));
  pk.pack_bin_body(a.data.data(), static_cast<std::uint32_t>(a.data.size()));
  mp_pack_text_key(pk, "dtype");
  pk.pack(a.dtype);
  mp_pack_text_key(pk, "shape");
  pk.pack_array(static_cast<std::uint32_t>(a.shape.size()));
  for (const auto n : a.shape)
    pk.pack(n);
}

// A number of the original's msgpack type with the value `v`.
void mp_pack_number(Packer& pk, const msgpack::object& o, const OJson& v,
                    const std::string& where) {
  if (!v.is_number()) {
    throw Error(where + ": the mapped value is not a number");
  }
  switch (o.type) {
    case msgpack::type::FLOAT32:
      pk.pack_float(static_cast<float>(v.get<double>()));
      return;
    case msgpack::type::FLOAT64:
      pk.pack_double(v.get<double>());
      return;
    default:
      pk.pack(v.get<std::int64_t>());
      return;
  }
}

void mp_repack(Packer& pk, const msgpack::object& o, const OJson& v, const std::string& where) {
  if (mp_is_ndarray(o)) {
    const NdArray original = mp_ndarray(o, where);
    mp_pack_ndarray(pk, from_json(v, original.dtype, original.shape, where));
    return;
  }
  if (o.type == msgpack::type::MAP && !mp_is_npgeneric(o)) {
    pk.pack_map(o.via.map.size);
    for (std::uint32_t i = 0; i < o.via.map.size; ++i) {
      const auto& kv = o.via.map.ptr[i];
      const std::string key = mp_is_text(kv.key) ? mp_text(kv.key) : std::to_string(i);
      pk.pack(kv.key);
      const auto it = v.is_object() ? v.find(key) : v.end();
      if (it == v.end()) {
        pk.pack(kv.val);
      } else {
        mp_repack(pk, kv.val, *it, where + "/" + key);
      }
    }
    return;
  }
  if (o.type == msgpack::type::ARRAY && v.is_array() && v.size() == o.via.array.size) {
    pk.pack_array(o.via.array.size);
    for (std::uint32_t i = 0; i < o.via.array.size; ++i) {
      mp_repack(pk, o.via.array.ptr[i], v[i], where + "/" + std::to_string(i));
    }
    return;
  }
  if (o.type == msgpack::type::FLOAT32 || o.type == msgpack::type::FLOAT64 ||
      o.type == msgpack::type::POSITIVE_INTEGER || o.type == msgpack::type::NEGATIVE_INTEGER) {
    mp_pack_number(pk, o, v, where);
    return;
  }
  pk.pack(o);  // strings, bin, booleans, nil, numpy scalars: as they were
}

// Every uint8 array of 2 or 3 axes under `o`, as JSON Pointers.
void mp_image_pointers(const msgpack::object& o, const std::string& at,
                       std::vector<std::string>& out) {
  if (mp_is_ndarray(o)) {
    const msgpack::object* dtype = mp_member(o, "dtype");
    const msgpack::object* shape = mp_member(o, "shape");
    if (dtype && mp_is_text(*dtype) && is_uint8_dtype(mp_text(*dtype)) && shape &&
        shape->type == msgpack::type::ARRAY &&
        (shape->via.array.size == 2 || shape->via.array.size == 3)) {
      out.push_back(at);
    }
    return;
  }
  if (o.type != msgpack::type::MAP || mp_is_npgeneric(o)) {
    return;
  }
  for (std::uint32_t i = 0; i < o.via.map.size; ++i) {
    const auto& kv = o.via.map.ptr[i];
    if (mp_is_text(kv.key)) {
      MemberPath one;
      one.keys = {mp_text(kv.key)};
      mp_image_pointers(kv.val, at + one.pointer(), out);
    }
  }
}

// Every single-precision value under `o` (see float32_pointers), as JSON Pointers of the
// to_json() view (map keys as mp_to_json spells them, list indices).
void mp_float32_pointers(const msgpack::object& o, const std::string& at,
                         std::vector<std::string>& out) {
  if (mp_is_ndarray(o) || mp_is_npgeneric(o)) {
    const msgpack::object* dtype = mp_member(o, "dtype");
    if (dtype && mp_is_text(*dtype) && is_float32_dtype(mp_text(*dtype)))
      out.push_back(at);
    return;
  }
  if (o.type == msgpack::type::FLOAT32) {
    out.push_back(at);
    return;
  }
  if (o.type == msgpack::type::MAP) {
    for (std::uint32_t i = 0; i < o.via.map.size; ++i) {
      const auto& kv = o.via.map.ptr[i];
      MemberPath one;
      one.keys = {mp_is_text(kv.key) ? mp_text(kv.key) : std::to_string(i)};
      mp_float32_pointers(kv.val, at + one.pointer(), out);
    }
    return;
  }
  if (o.type == msgpack::type::ARRAY) {
    for (std::uint32_t i = 0; i < o.via.array.size; ++i)
      mp_float32_pointers(o.via.array.ptr[i], at + "/" + std::to_string(i), out);
  }
}

// Packs `o` (at the keys `at`) with each value named by `replaced` swapped for its array.
void mp_pack_replacing(Packer& pk, const msgpack::object& o, std::vector<std::string>& at,
                       const std::vector<std::pair<MemberPath, NdArray>>& replaced) {
  for (const auto& [path, array] : replaced) {
    if (path.keys == at) {
      mp_pack_ndarray(pk, array);
      return;
    }
  }
  bool below = false;  // a replaced value lies inside `o`
  for (const auto& entry : replaced) {
    const auto& keys = entry.first.keys;
    below = below || (keys.size() > at.size() && std::equal(at.begin(), at.end(), keys.begin()));
  }
  if (!below || o.type != msgpack::type::MAP || mp_is_ndarray(o) || mp_is_npgeneric(o)) {
    pk.pack(o);
    return;
  }
  pk.pack_map(o.via.map.size);
  for (std::uint32_t i = 0; i < o.via.map.size; ++i) {
    const auto& kv = o.via.map.ptr[i];
    pk.pack(kv.key);
    if (!mp_is_text(kv.key)) {
      pk.pack(kv.val);
      continue;
    }
    at.push_back(mp_text(kv.key));
    mp_pack_replacing(pk, kv.val, at, replaced);
    at.pop_back();
  }
}

}  // namespace

struct MsgpackDocument::Impl {
  msgpack::object_handle handle;
};

MsgpackDocument::MsgpackDocument(std::string_view bytes, std::size_t limit)
    : m_impl(std::make_unique<Impl>()) {
  const auto n = static_cast<std::size_t>(std::min<std::size_t>(limit, 0xffffffffu));
  const msgpack::unpack_limit limits(n, n, n, n, n, 64);
  std::size_t offset = 0;
  try {
    m_impl->handle = msgpack::unpack(bytes.data(), bytes.size(), offset, nullptr, nullptr, limits);
  } catch (const std::exception& e) {
    throw Error(std::string("not a msgpack message (") + e.what() + ")");
  }
  if (offset != bytes.size()) {
    throw Error("not one msgpack message: " + std::to_string(bytes.size() - offset) +
                " bytes after it");
  }
}

MsgpackDocument::~MsgpackDocument() = default;
MsgpackDocument::MsgpackDocument(MsgpackDocument&&) noexcept = default;
MsgpackDocument& MsgpackDocument::operator=(MsgpackDocument&&) noexcept = default;

bool MsgpackDocument::is_map() const {
  return m_impl->handle.get().type == msgpack::type::MAP;
}

bool MsgpackDocument::is_array() const {
  return mp_is_ndarray(m_impl->handle.get());
}

namespace {

const msgpack::object* mp_find(const msgpack::object& root, const MemberPath& path) {
  const msgpack::object* at = &root;
  for (const auto& key : path.keys) {
    if (mp_is_ndarray(*at) || mp_is_npgeneric(*at)) {
      return nullptr;
    }
    at = mp_member(*at, key);
    if (!at) {
      return nullptr;
    }
  }
  return at;
}

}  // namespace

bool MsgpackDocument::has(const MemberPath& path) const {
  return mp_find(m_impl->handle.get(), path) != nullptr;
}

bool MsgpackDocument::has_array(const MemberPath& path) const {
  const msgpack::object* o = mp_find(m_impl->handle.get(), path);
  return o && mp_is_ndarray(*o);
}

NdArray MsgpackDocument::array(const MemberPath& path) const {
  const msgpack::object* o = mp_find(m_impl->handle.get(), path);
  if (!o || !mp_is_ndarray(*o)) {
    throw Error("the request's " + path.display() + " is not a msgpack-numpy array");
  }
  return mp_ndarray(*o, path.display());
}

std::optional<std::string> MsgpackDocument::string(const MemberPath& path) const {
  const msgpack::object* o = mp_find(m_impl->handle.get(), path);
  if (!o || o->type != msgpack::type::STR)
    return std::nullopt;
  return mp_text(*o);
}

std::vector<std::string> MsgpackDocument::image_pointers() const {
  std::vector<std::string> out;
  mp_image_pointers(m_impl->handle.get(), "", out);
  return out;
}

std::vector<std::string> MsgpackDocument::float32_pointers() const {
  std::vector<std::string> out;
  mp_float32_pointers(m_impl->handle.get(), "", out);
  return out;
}

OJson MsgpackDocument::to_json() const {
  return mp_to_json(m_impl->handle.get(), "");
}

std::string MsgpackDocument::pack_with(
    const std::vector<std::pair<MemberPath, NdArray>>& replaced) const {
  msgpack::sbuffer buffer;
  Packer pk(&buffer);
  std::vector<std::string> at;
  mp_pack_replacing(pk, m_impl->handle.get(), at, replaced);
  return std::string(buffer.data(), buffer.size());
}

std::string MsgpackDocument::repack(const OJson& values) const {
  msgpack::sbuffer buffer;
  Packer pk(&buffer);
  mp_repack(pk, m_impl->handle.get(), values, "");
  return std::string(buffer.data(), buffer.size());
}

}  // namespace eq::serve
