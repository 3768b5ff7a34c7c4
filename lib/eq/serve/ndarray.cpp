#include "eq/serve/ndarray.hpp"

#include <cmath>
#include <cstring>
#include <limits>
#include <type_traits>

#include "eq/error.hpp"

namespace eq::serve {
namespace {

// The dtype's kind and size, byte order checked.
struct NdKind {
  char kind;  // 'b', 'u', 'i', 'f'
  std::size_t size;
};

NdKind ndarray_kind(const std::string& dtype) {
  if (is_uint8_dtype(dtype)) {
    return {'u', 1};
  }
  const bool order_ok =
      dtype.size() == 3 && (dtype[0] == '<' || dtype[0] == '|' || dtype[0] == '=');
  if (order_ok) {
    const std::string rest = dtype.substr(1);
    for (const auto& [name, kind, size] : {std::tuple{"b1", 'b', 1},
                                           {"u1", 'u', 1},
                                           {"u2", 'u', 2},
                                           {"u4", 'u', 4},
                                           {"u8", 'u', 8},
                                           {"i1", 'i', 1},
                                           {"i2", 'i', 2},
                                           {"i4", 'i', 4},
                                           {"i8", 'i', 8},
                                           {"f4", 'f', 4},
                                           {"f8", 'f', 8}}) {
      if (rest == name) {
        // '<' and '|' are spelt as numpy spells them; a 1-byte type has no order.
        return {kind, static_cast<std::size_t>(size)};
      }
    }
  }
  throw Error("unsupported dtype " + quote(dtype) +
              " (bool, unsigned and signed integers, float32 and float64 are; little-endian)");
}

template <typename T>
double ndarray_load(const char* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return static_cast<double>(v);
}

template <typename T>
void ndarray_store(double value, char* p, const std::string& where) {
  T v;
  if constexpr (std::is_floating_point_v<T>) {
    v = static_cast<T>(value);
  } else {
    if (!std::isfinite(value) || value < static_cast<double>(std::numeric_limits<T>::lowest()) ||
        value > static_cast<double>(std::numeric_limits<T>::max())) {
      throw Error(where + ": " + std::to_string(value) + " does not fit the array's integer type");
    }
    v = static_cast<T>(std::llround(value));
  }
  std::memcpy(p, &v, sizeof v);
}

double ndarray_element(const NdKind& k, const char* p) {
  switch (k.kind) {
    case 'b':
      return *p != 0 ? 1.0 : 0.0;
    case 'u':
      return k.size == 1   ? ndarray_load<std::uint8_t>(p)
             : k.size == 2 ? ndarray_load<std::uint16_t>(p)
             : k.size == 4 ? ndarray_load<std::uint32_t>(p)
                           : ndarray_load<std::uint64_t>(p);
    case 'i':
      return k.size == 1   ? ndarray_load<std::int8_t>(p)
             : k.size == 2 ? ndarray_load<std::int16_t>(p)
             : k.size == 4 ? ndarray_load<std::int32_t>(p)
                           : ndarray_load<std::int64_t>(p);
    default:
      return k.size == 4 ? ndarray_load<float>(p) : ndarray_load<double>(p);
  }
}

void ndarray_set(const NdKind& k, const nlohmann::ordered_json& value, char* p,
                 const std::string& where) {
  if (k.kind == 'b') {
    if (!value.is_boolean() && !value.is_number()) {
      throw Error(where + ": expected a boolean or a number");
    }
    *p = static_cast<char>(value.is_boolean() ? value.get<bool>() : value.get<double>() != 0.0);
    return;
  }
  if (!value.is_number()) {
    throw Error(where + ": expected a number, not " + std::string(value.type_name()));
  }
  const double v = value.get<double>();
  switch (k.kind) {
    case 'u':
      if (k.size == 1)
        return ndarray_store<std::uint8_t>(v, p, where);
      if (k.size == 2)
        return ndarray_store<std::uint16_t>(v, p, where);
      if (k.size == 4)
        return ndarray_store<std::uint32_t>(v, p, where);
      return ndarray_store<std::uint64_t>(v, p, where);
    case 'i':
      if (k.size == 1)
        return ndarray_store<std::int8_t>(v, p, where);
      if (k.size == 2)
        return ndarray_store<std::int16_t>(v, p, where);
      if (k.size == 4)
        return ndarray_store<std::int32_t>(v, p, where);
      return ndarray_store<std::int64_t>(v, p, where);
    default:
      if (k.size == 4)
        return ndarray_store<float>(v, p, where);
      return ndarray_store<double>(v, p, where);
  }
}

nlohmann::ordered_json ndarray_nest(const NdArray& a, const NdKind& k, std::size_t axis,
                                    std::size_t& offset) {
  if (axis == a.shape.size()) {
    const double v = ndarray_element(k, a.data.data() + offset);
    offset += k.size;
    if (k.kind == 'b')
      return nlohmann::ordered_json(v != 0.0);
    if (k.kind == 'f')
      return nlohmann::ordered_json(v);
    if (k.kind == 'u')
      return nlohmann::ordered_json(static_cast<std::uint64_t>(v));
    return nlohmann::ordered_json(static_cast<std::int64_t>(v));
  }
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (std::int64_t i = 0; i < a.shape[axis]; ++i) {
    list.push_back(ndarray_nest(a, k, axis + 1, offset));
  }
  return list;
}

void ndarray_fill(const nlohmann::ordered_json& value, const NdKind& k,
                  const std::vector<std::int64_t>& shape, std::size_t axis, char*& out,
                  const std::string& where) {
  if (axis == shape.size()) {
    ndarray_set(k, value, out, where);
    out += k.size;
    return;
  }
  if (!value.is_array() || static_cast<std::int64_t>(value.size()) != shape[axis]) {
    throw Error(where + ": expected an array of " + std::to_string(shape[axis]) +
                " values on axis " + std::to_string(axis) + " (the shape the server answered)");
  }
  for (std::size_t i = 0; i < value.size(); ++i) {
    ndarray_fill(value[i], k, shape, axis + 1, out, where + "/" + std::to_string(i));
  }
}

}  // namespace

std::size_t dtype_item_size(const std::string& dtype) {
  return ndarray_kind(dtype).size;
}

std::size_t dtype_item_size_or_zero(const std::string& dtype) {
  if (is_uint8_dtype(dtype)) {
    return 1;
  }
  try {
    return ndarray_kind(dtype).size;
  } catch (const Error&) {
    return 0;
  }
}

std::size_t array_bytes(const std::vector<std::int64_t>& shape, std::size_t item_size,
                        std::size_t limit) {
  std::size_t bytes = item_size;
  for (const std::int64_t n : shape) {
    if (n < 0) {
      throw Error("an array shape with a negative axis (" + std::to_string(n) + ")");
    }
    const auto un = static_cast<std::size_t>(n);
    if (un != 0 && bytes > limit / un) {
      throw Error("an array of more than " + std::to_string(limit) + " bytes");
    }
    bytes *= un;
  }
  return bytes;
}

std::size_t NdArray::count() const {
  return array_bytes(shape, 1, std::numeric_limits<std::size_t>::max());
}

nlohmann::ordered_json to_json(const NdArray& array) {
  const NdKind k = ndarray_kind(array.dtype);
  if (array.data.size() != array.count() * k.size) {
    throw Error("an array whose data (" + std::to_string(array.data.size()) +
                " bytes) does not match its shape");
  }
  std::size_t offset = 0;
  return ndarray_nest(array, k, 0, offset);
}

NdArray from_json(const nlohmann::ordered_json& value, const std::string& dtype,
                  const std::vector<std::int64_t>& shape, const std::string& where) {
  const NdKind k = ndarray_kind(dtype);
  NdArray array{dtype, shape, {}};
  array.data.resize(array.count() * k.size);
  char* out = array.data.data();
  ndarray_fill(value, k, shape, 0, out, where);
  return array;
}

bool is_float32_dtype(const std::string& dtype) {
  try {
    const NdKind kind = ndarray_kind(dtype);
    return kind.kind == 'f' && kind.size == 4;
  } catch (const Error&) {
    return false;
  }
}

bool is_uint8_dtype(const std::string& dtype) {
  // numpy's spellings of uint8 (np.dtype accepts each): the descr json-numpy and dtype.str
  // write, and the names a client may write by hand.
  for (const char* name : {"|u1", "<u1", ">u1", "=u1", "u1", "uint8", "B", "|B", "=B", "<B"}) {
    if (dtype == name) {
      return true;
    }
  }
  return false;
}

std::string layout_name(ImageLayout layout) {
  switch (layout) {
    case ImageLayout::hwc:
      return "hwc";
    case ImageLayout::chw:
      return "chw";
    case ImageLayout::detect:
      break;
  }
  return "detect";
}

namespace {

std::string shape_text(const std::vector<std::int64_t>& s) {
  std::string text;
  for (const auto n : s)
    text += (text.empty() ? "" : ", ") + std::to_string(n);
  return "[" + text + "]";
}

bool channel_count(std::int64_t n) {
  return n >= 1 && n <= 4;
}

}  // namespace

ImageArray to_image(const NdArray& array, ImageLayout layout, const std::string& where) {
  if (!is_uint8_dtype(array.dtype)) {
    throw Error(where + ": an image must be uint8 (dtype '|u1'), not " + quote(array.dtype));
  }
  const auto& s = array.shape;
  ImageArray out;
  out.layout = ImageLayout::hwc;
  if (s.size() == 3) {
    const bool hwc = channel_count(s[2]);
    const bool chw = channel_count(s[0]);
    if (layout == ImageLayout::detect) {
      if (hwc && chw) {
        throw Error(where + ": an image of shape " + shape_text(s) +
                    " could be H x W x C or C x H x W: say which with --layout hwc or chw");
      }
      out.layout = chw ? ImageLayout::chw : ImageLayout::hwc;
    } else {
      out.layout = layout;
    }
    if (!(out.layout == ImageLayout::hwc ? hwc : chw)) {
      throw Error(where + ": an image of shape " + shape_text(s) + " is not " +
                  (out.layout == ImageLayout::hwc ? "H x W x C" : "C x H x W") + " with C 1 to 4" +
                  (layout == ImageLayout::detect ? "" : " (--layout " + layout_name(layout) + ")"));
    }
    out.channel_axis = true;
  } else if (s.size() != 2) {
    throw Error(where +
                ": an image must have the shape [H, W], [H, W, C] or [C, H, W] with C 1 "
                "to 4, not " +
                shape_text(s));
  }
  const bool first = out.layout == ImageLayout::chw;
  const std::int64_t h = first ? s[1] : s[0];
  const std::int64_t w = first ? s[2] : s[1];
  const std::int64_t c = s.size() == 2 ? 1 : (first ? s[0] : s[2]);
  if (h < 1 || w < 1 || h > std::numeric_limits<int>::max() ||
      w > std::numeric_limits<int>::max()) {
    throw Error(where + ": an image of shape " + shape_text(s) + " has no pixels");
  }
  if (array.data.size() != array.count()) {
    throw Error(where + ": the image data does not match its shape");
  }
  const int rows = static_cast<int>(h);
  const int cols = static_cast<int>(w);
  const int channels = static_cast<int>(c);
  out.image = cv::Mat(rows, cols, CV_8UC(channels));
  if (!first || channels == 1) {
    std::memcpy(out.image.data, array.data.data(), array.data.size());
    return out;
  }
  // Channel planes interleaved into pixels.
  const std::size_t plane = static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols);
  const auto* src = reinterpret_cast<const std::uint8_t*>(array.data.data());
  for (int y = 0; y < rows; ++y) {
    std::uint8_t* row = out.image.ptr<std::uint8_t>(y);
    const std::size_t base = static_cast<std::size_t>(y) * static_cast<std::size_t>(cols);
    for (int x = 0; x < cols; ++x) {
      for (int k = 0; k < channels; ++k) {
        row[x * channels + k] = src[static_cast<std::size_t>(k) * plane + base + x];
      }
    }
  }
  return out;
}

NdArray from_image(const cv::Mat& image, ImageLayout layout, bool channel_axis) {
  CV_Assert(image.depth() == CV_8U);
  const int channels = image.channels();
  const bool axis = channels > 1 || channel_axis;
  const bool first = axis && layout == ImageLayout::chw;
  NdArray array{"|u1", {}, {}};
  if (first) {
    array.shape = {channels, image.rows, image.cols};
  } else {
    array.shape = {image.rows, image.cols};
    if (axis) {
      array.shape.push_back(channels);
    }
  }
  const std::size_t row = static_cast<std::size_t>(image.cols) * image.elemSize();
  array.data.resize(row * static_cast<std::size_t>(image.rows));
  if (!first || channels == 1) {
    for (int y = 0; y < image.rows; ++y) {
      std::memcpy(array.data.data() + row * static_cast<std::size_t>(y), image.ptr(y), row);
    }
    return array;
  }
  const std::size_t plane =
      static_cast<std::size_t>(image.rows) * static_cast<std::size_t>(image.cols);
  auto* dst = reinterpret_cast<std::uint8_t*>(array.data.data());
  for (int y = 0; y < image.rows; ++y) {
    const std::uint8_t* src = image.ptr<std::uint8_t>(y);
    const std::size_t base = static_cast<std::size_t>(y) * static_cast<std::size_t>(image.cols);
    for (int x = 0; x < image.cols; ++x) {
      for (int k = 0; k < channels; ++k) {
        dst[static_cast<std::size_t>(k) * plane + base + x] = src[x * channels + k];
      }
    }
  }
  return array;
}

}  // namespace eq::serve
