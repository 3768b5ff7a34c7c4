#include "eq/serve/json_numpy.hpp"

#include "eq/error.hpp"
#include "eq/serve/base64.hpp"

namespace eq::serve {
namespace {

using OJson = nlohmann::ordered_json;

void json_numpy_walk(OJson& value, const OJson::json_pointer& at, std::size_t limit,
                     std::vector<NumpySlot>& slots) {
  if (is_numpy_object(value)) {
    NdArray array = decode_numpy_object(value, limit, at.to_string());
    slots.push_back({at, array.dtype, array.shape});
    value = to_json(array);
    return;
  }
  if (value.is_object()) {
    for (auto& [key, member] : value.items()) {
      json_numpy_walk(member, at / key, limit, slots);
    }
  } else if (value.is_array()) {
    for (std::size_t i = 0; i < value.size(); ++i) {
      json_numpy_walk(value[i], at / i, limit, slots);
    }
  }
}

}  // namespace

bool is_numpy_object(const OJson& value) {
  return value.is_object() && value.contains("__numpy__");
}

NdArray decode_numpy_object(const OJson& value, std::size_t limit, const std::string& where) {
  const std::string at = where.empty() ? "the document" : where;
  const auto data = value.find("__numpy__");
  const auto dtype = value.find("dtype");
  const auto shape = value.find("shape");
  if (data == value.end() || !data->is_string()) {
    throw Error(at + ": a json-numpy array needs \"__numpy__\": a base64 string");
  }
  if (dtype == value.end() || !dtype->is_string()) {
    throw Error(at + ": a json-numpy array needs \"dtype\": a string");
  }
  if (shape == value.end() || !shape->is_array()) {
    throw Error(at + ": a json-numpy array needs \"shape\": an array of sizes");
  }
  NdArray array;
  array.dtype = dtype->get<std::string>();
  for (const auto& n : *shape) {
    if (!n.is_number_integer()) {
      throw Error(at + ": \"shape\" must hold integers, not " + n.dump());
    }
    array.shape.push_back(n.get<std::int64_t>());
  }
  std::size_t bytes = 0;
  try {
    bytes = array_bytes(array.shape, dtype_item_size(array.dtype), limit);
  } catch (const Error& e) {
    throw Error(at + ": " + e.what());
  }
  const auto& text = data->get_ref<const std::string&>();
  if (decoded_base64_size(text) != bytes) {
    throw Error(at + ": " + std::to_string(decoded_base64_size(text)) +
                " bytes of data for a shape and dtype of " + std::to_string(bytes) + " bytes");
  }
  array.data = decode_base64(text, limit, at);
  return array;
}

OJson encode_numpy_object(const NdArray& array) {
  OJson shape = OJson::array();
  for (const auto n : array.shape) {
    shape.push_back(n);
  }
  return OJson{{"__numpy__", encode_base64(array.data)}, {"dtype", array.dtype}, {"shape", shape}};
}

std::vector<NumpySlot> unpack_numpy(OJson& document, std::size_t limit) {
  std::vector<NumpySlot> slots;
  json_numpy_walk(document, OJson::json_pointer(), limit, slots);
  return slots;
}

void pack_numpy(OJson& document, const std::vector<NumpySlot>& slots) {
  for (const auto& slot : slots) {
    OJson& value = document.at(slot.pointer);
    value = encode_numpy_object(from_json(value, slot.dtype, slot.shape, slot.pointer.to_string()));
  }
}

}  // namespace eq::serve
