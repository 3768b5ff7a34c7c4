#include "eq/serve/json_numpy.hpp"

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

namespace {

// Whether numpy's np.dtype() reads `text` (descr_to_dtype does for a string): a type code with
// an optional byte order and item size ("<f8", "|u1", "<c16", "S5", "?"), or a name.
bool numpy_knows_dtype(const std::string& text) {
  std::string s = text;
  if (!s.empty() && (s[0] == '<' || s[0] == '>' || s[0] == '|' || s[0] == '=')) {
    s.erase(0, 1);
  }
  if (s.empty()) {
    return false;
  }
  const std::string codes = "?bBhHiIlLqQpPefdgFDGSaUVOMmc";
  if (s.size() == 1 && codes.find(s[0]) != std::string::npos) {
    return true;
  }
  if (std::string("biufcSaUVmM").find(s[0]) != std::string::npos && s.size() > 1) {
    const bool digits = s.find_first_not_of("0123456789", 1) == std::string::npos;
    if (digits) {
      return true;
    }
  }
  for (const char* name :
       {"bool",       "int8",       "int16",   "int32",   "int64",   "uint8",    "uint16",
        "uint32",     "uint64",     "float16", "float32", "float64", "float128", "complex64",
        "complex128", "complex256", "str",     "bytes",   "object",  "half",     "single",
        "double",     "longdouble", "int",     "float",   "complex"}) {
    if (s == name) {
      return true;
    }
  }
  return false;
}

// The shape json-numpy reshapes to: a list of sizes (one of them may be -1, inferred from the
// data), or one size.
std::vector<std::int64_t> numpy_shape(const OJson& shape, const std::string& at) {
  std::vector<std::int64_t> out;
  if (shape.is_number_integer()) {
    out.push_back(shape.get<std::int64_t>());
  } else if (shape.is_array()) {
    for (const auto& n : shape) {
      if (!n.is_number_integer()) {
        throw NumpyDecodeError(at + ": \"shape\" must hold integers, not " + n.dump());
      }
      out.push_back(n.get<std::int64_t>());
    }
  } else {
    throw NumpyDecodeError(at + ": \"shape\" must be an array of sizes, not " + shape.dump());
  }
  int inferred = 0;
  for (const auto n : out) {
    if (n == -1) {
      ++inferred;
    } else if (n < 0) {
      throw NumpyDecodeError(at + ": \"shape\" has a negative size (" + std::to_string(n) + ")");
    }
  }
  if (inferred > 1) {
    throw NumpyDecodeError(at + ": \"shape\" can only infer one size (-1)");
  }
  return out;
}

// The empty shape (and 0, false, null) asks for element 0: json-numpy's scalar.
bool numpy_scalar_shape(const OJson& shape) {
  return (shape.is_array() && shape.empty()) || shape.is_null() ||
         (shape.is_boolean() && !shape.get<bool>()) ||
         (shape.is_number_integer() && shape.get<std::int64_t>() == 0);
}

std::string numpy_data(const std::string& text, std::size_t limit, const std::string& at) {
  // The common case (what numpy wrote): plain base64 with its padding, which OpenSSL decodes
  // (and refuses anything else); what it refuses is decoded the way Python decodes it.
  try {
    if (text.size() % 4 == 0) {
      try {
        return decode_base64(text, limit, at);
      } catch (const Error&) {
      }
    }
    return decode_base64_python(text, limit, at);
  } catch (const Error& e) {
    throw NumpyDecodeError(e.what());
  }
}

}  // namespace

NdArray decode_numpy_object(const OJson& value, std::size_t limit, const std::string& where) {
  const std::string at = where.empty() ? "the document" : where;
  const auto data = value.find("__numpy__");
  const auto dtype = value.find("dtype");
  const auto shape = value.find("shape");
  if (data == value.end() || !data->is_string()) {
    throw NumpyDecodeError(at + ": a json-numpy array needs \"__numpy__\": a base64 string");
  }
  if (dtype == value.end() || !(dtype->is_string() || dtype->is_array())) {
    throw NumpyDecodeError(at + ": a json-numpy array needs \"dtype\": a string");
  }
  if (dtype->is_array()) {
    throw Error(at + ": a structured dtype " + dtype->dump() + " (not an array of numbers)");
  }
  NdArray array;
  array.dtype = dtype->get<std::string>();
  if (!numpy_knows_dtype(array.dtype)) {
    throw NumpyDecodeError(at + ": " + quote(array.dtype) + " is not a numpy dtype");
  }
  if (shape == value.end()) {
    throw NumpyDecodeError(at + ": a json-numpy array needs \"shape\": an array of sizes");
  }
  const bool scalar = numpy_scalar_shape(*shape);
  std::vector<std::int64_t> sizes = scalar ? std::vector<std::int64_t>{} : numpy_shape(*shape, at);
  const std::size_t item = dtype_item_size_or_zero(array.dtype);
  if (item == 0) {
    throw Error(at + ": unsupported dtype " + quote(array.dtype) +
                " (bool, unsigned and signed integers, float32 and float64 are; little-endian)");
  }
  // The shape's size is checked against the limit before decoding (array_bytes); the decoder
  // stops at the limit too.
  if (!sizes.empty()) {
    std::vector<std::int64_t> known_sizes;
    for (const auto n : sizes) {
      known_sizes.push_back(n == -1 ? 1 : n);
    }
    try {
      (void)array_bytes(known_sizes, item, limit);
    } catch (const Error& e) {
      throw Error(at + ": " + e.what());
    }
  }
  const auto& text = data->get_ref<const std::string&>();
  array.data = numpy_data(text, limit, at);
  if (array.data.size() % item != 0) {
    throw NumpyDecodeError(at + ": " + std::to_string(array.data.size()) +
                           " bytes of data are not a whole number of " + quote(array.dtype) +
                           " items");
  }
  const std::size_t count = array.data.size() / item;
  if (scalar) {
    if (count == 0) {
      throw NumpyDecodeError(at + ": a scalar without data");
    }
    array.data.resize(item);  // element 0
    return array;
  }
  std::size_t known = 1;
  for (const auto n : sizes) {
    if (n != -1) {
      known *= static_cast<std::size_t>(n);
    }
  }
  for (auto& n : sizes) {
    if (n == -1) {
      if (known == 0 || count % known != 0) {
        throw NumpyDecodeError(at + ": cannot infer the size -1 of \"shape\" from " +
                               std::to_string(count) + " items");
      }
      n = static_cast<std::int64_t>(count / known);
      known = count;
    }
  }
  if (known != count) {
    throw NumpyDecodeError(at + ": " + std::to_string(array.data.size()) +
                           " bytes of data for a shape and dtype of " +
                           std::to_string(known * item) + " bytes");
  }
  array.shape = std::move(sizes);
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
