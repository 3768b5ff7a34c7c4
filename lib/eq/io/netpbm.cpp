#include "eq/io/netpbm.hpp"

#include <algorithm>
#include <bit>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstring>
#include <vector>

#include "eq/error.hpp"
#include "eq/io/codec.hpp"

namespace eq::io {
namespace {

constexpr std::size_t kMaxHeaderBytes = std::size_t(1) << 20;

bool is_netpbm_space(int c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}
bool is_digit(int c) {
  return c >= '0' && c <= '9';
}

std::string shown(int c) {
  if (c >= 0x21 && c < 0x7f) {
    return quote(std::string(1, static_cast<char>(c)));
  }
  const unsigned char byte = static_cast<unsigned char>(c);
  return "byte " + hex_bytes(ByteSpan(&byte, 1));
}

// Reads a header byte by byte, so that it never consumes more than the header.
template <class Source>
class HeaderReader {
 public:
  HeaderReader(Source& source, const std::string& what) : m_source(source), m_what(what) {}

  int get() {
    const int c = m_source.get();
    if (c < 0) {
      throw Error(m_what + " is truncated: it ends inside its netpbm header");
    }
    if (++m_consumed > kMaxHeaderBytes) {
      throw Error(m_what + " has a netpbm header longer than " + std::to_string(kMaxHeaderBytes) +
                  " bytes");
    }
    return c;
  }

  void skip_comment() {
    for (int c = get(); c != '\n' && c != '\r'; c = get()) {
    }
  }

  // The next byte that is neither whitespace nor inside a comment.
  int next_token_start() {
    for (;;) {
      const int c = get();
      if (c == '#') {
        skip_comment();
      } else if (!is_netpbm_space(c)) {
        return c;
      }
    }
  }

  // A decimal number ended by one whitespace byte (or a comment), both consumed.
  std::uint64_t number(const char* field) {
    int c = next_token_start();
    if (!is_digit(c)) {
      throw bad(std::string("expected its ") + field + ", found " + shown(c));
    }
    std::uint64_t value = 0;
    for (; is_digit(c); c = get()) {
      value = value * 10 + static_cast<unsigned>(c - '0');
      if (value > INT_MAX) {
        throw bad(std::string("its ") + field + " is too large");
      }
    }
    end_token(c, field);
    return value;
  }

  // A token of non-space bytes ended by one whitespace byte (or a comment), both consumed.
  std::string word(const char* field) {
    int c = next_token_start();
    std::string text;
    for (; !is_netpbm_space(c) && c != '#'; c = get()) {
      text += static_cast<char>(c);
      if (text.size() > 64) {
        throw bad(std::string("its ") + field + " is too long");
      }
    }
    end_token(c, field);
    return text;
  }

  // One line without its end ('\n' consumed).
  std::string line() {
    std::string text;
    for (int c = get(); c != '\n'; c = get()) {
      text += static_cast<char>(c);
    }
    return text;
  }

  Error bad(const std::string& problem) const {
    return Error(m_what + " has a bad netpbm header: " + problem);
  }

 private:
  void end_token(int c, const char* field) {
    if (c == '#') {
      skip_comment();
    } else if (!is_netpbm_space(c)) {
      throw bad(std::string("unexpected ") + shown(c) + " after its " + field);
    }
  }

  Source& m_source;
  const std::string& m_what;
  std::size_t m_consumed = 0;
};

int checked_size(std::uint64_t value, const char* field, const auto& reader) {
  if (value < 1) {
    throw reader.bad(std::string("its ") + field + " is 0");
  }
  return static_cast<int>(value);
}

template <class Source>
void read_pam_header(HeaderReader<Source>& reader, NetpbmHeader& header) {
  std::uint64_t width = 0, height = 0, depth = 0, maxval = 0;
  for (;;) {
    std::string text = reader.line();
    const auto first = text.find_first_not_of(" \t\r\v\f");
    if (first == std::string::npos || text[first] == '#') {
      continue;
    }
    const auto key_end = text.find_first_of(" \t\r\v\f", first);
    const std::string key = text.substr(first, key_end - first);
    std::string value;
    if (key_end != std::string::npos) {
      const auto value_start = text.find_first_not_of(" \t\r\v\f", key_end);
      const auto value_end = text.find_last_not_of(" \t\r\v\f");
      if (value_start != std::string::npos) {
        value = text.substr(value_start, value_end + 1 - value_start);
      }
    }
    if (key == "ENDHDR") {
      break;
    }
    if (key == "TUPLTYPE") {
      header.tuple_type += (header.tuple_type.empty() ? "" : " ") + value;
      continue;
    }
    std::uint64_t* field = key == "WIDTH"    ? &width
                           : key == "HEIGHT" ? &height
                           : key == "DEPTH"  ? &depth
                           : key == "MAXVAL" ? &maxval
                                             : nullptr;
    if (field == nullptr) {
      throw reader.bad("unknown PAM header line " + quote(text));
    }
    const char* end = value.data() + value.size();
    const auto [ptr, ec] = std::from_chars(value.data(), end, *field);
    if (ec != std::errc() || ptr != end || value.empty() || *field > INT_MAX) {
      throw reader.bad("bad value in PAM header line " + quote(text));
    }
  }
  if (width == 0 || height == 0 || depth == 0 || maxval == 0) {
    throw reader.bad("it lacks a WIDTH, HEIGHT, DEPTH or MAXVAL line (or one of them is 0)");
  }
  if (depth > 4) {
    throw reader.bad("its DEPTH is " + std::to_string(depth) + "; eq-tools reads 1 to 4 channels");
  }
  header.width = static_cast<int>(width);
  header.height = static_cast<int>(height);
  header.channels = static_cast<int>(depth);
  header.maxval = static_cast<int>(maxval);
}

template <class Source>
void read_netpbm_header(Source& source, NetpbmHeader& header, const std::string& what) {
  HeaderReader<Source> reader(source, what);
  const int p = reader.get();
  const int kind = reader.get();
  if (p != 'P' || !is_netpbm_space(reader.get())) {
    throw reader.bad("no netpbm magic number");
  }
  header = NetpbmHeader{};
  header.magic = static_cast<char>(kind);
  switch (kind) {
    case '7':
      read_pam_header(reader, header);
      break;
    case 'f':
    case 'F': {
      header.channels = kind == 'F' ? 3 : 1;
      header.width = checked_size(reader.number("width"), "width", reader);
      header.height = checked_size(reader.number("height"), "height", reader);
      const std::string scale = reader.word("scale");
      char* end = nullptr;
      const double value = std::strtod(scale.c_str(), &end);
      if (scale.empty() || *end != '\0' || !std::isfinite(value) || value == 0) {
        throw reader.bad("its scale " + quote(scale) + " is not a nonzero number");
      }
      header.little_endian = value < 0;
      break;
    }
    case '1':
    case '2':
    case '3':
    case '4':
    case '5':
    case '6': {
      header.channels = kind == '3' || kind == '6' ? 3 : 1;
      header.width = checked_size(reader.number("width"), "width", reader);
      header.height = checked_size(reader.number("height"), "height", reader);
      const bool bitmap = kind == '1' || kind == '4';
      header.maxval = bitmap ? 1 : checked_size(reader.number("maxval"), "maxval", reader);
      break;
    }
    default:
      throw reader.bad("unknown netpbm magic number P" + std::string(1, char(kind)));
  }
  if (header.maxval > 65535) {
    throw reader.bad("its maxval " + std::to_string(header.maxval) + " is above 65535");
  }
}

[[noreturn]] void truncated(const std::string& what, std::uint64_t expected, std::uint64_t got,
                            const char* unit) {
  throw Error(what + " is truncated: expected " + std::to_string(expected) + " " + unit + ", got " +
              std::to_string(got));
}

// Scales samples of maxval `maxval` to the full range of their depth, clamping larger values.
void scale_samples(cv::Mat& image, int maxval) {
  const std::size_t count = image.total() * image.channels();
  if (image.depth() == CV_8U) {
    if (maxval == 255) {
      return;
    }
    unsigned char table[256];
    for (int v = 0; v < 256; ++v) {
      table[v] = static_cast<unsigned char>((std::min(v, maxval) * 255 + maxval / 2) / maxval);
    }
    unsigned char* p = image.data;
    for (std::size_t i = 0; i < count; ++i) {
      p[i] = table[p[i]];
    }
    return;
  }
  if (maxval == 65535) {
    return;
  }
  auto* p = reinterpret_cast<std::uint16_t*>(image.data);
  const std::uint32_t m = static_cast<std::uint32_t>(maxval);
  for (std::size_t i = 0; i < count; ++i) {
    const std::uint32_t v = std::min<std::uint32_t>(p[i], m);
    p[i] = static_cast<std::uint16_t>((v * 65535u + m / 2) / m);
  }
}

template <class Source>
void read_binary(Source& source, const NetpbmHeader& header, cv::Mat& out,
                 const std::string& what) {
  const std::uint64_t expected = header.raster_bytes();
  if (header.magic == '4') {
    const std::size_t row_bytes = (static_cast<std::size_t>(header.width) + 7) / 8;
    std::vector<unsigned char> row(row_bytes);
    for (int y = 0; y < header.height; ++y) {
      const std::size_t got = source.read(row.data(), row_bytes);
      if (got < row_bytes) {
        truncated(what, expected, y * row_bytes + got, "bytes of pixels");
      }
      unsigned char* target = out.ptr(y);
      for (int x = 0; x < header.width; ++x) {
        target[x] = (row[x >> 3] >> (7 - (x & 7)) & 1) ? 0 : 255;
      }
    }
    return;
  }
  if (header.format() == Format::pfm) {
    const std::size_t row_bytes = out.cols * out.elemSize();
    for (int y = 0; y < header.height; ++y) {
      const std::size_t got = source.read(out.ptr(header.height - 1 - y), row_bytes);
      if (got < row_bytes) {
        truncated(what, expected, y * row_bytes + got, "bytes of pixels");
      }
    }
    const bool little = std::endian::native == std::endian::little;
    if (header.little_endian != little) {
      swap_bytes32(out.data, out.data, out.total() * out.channels());
    }
    return;
  }
  const std::size_t got = source.read(out.data, expected);
  if (got < expected) {
    truncated(what, expected, got, "bytes of pixels");
  }
  if (out.depth() == CV_16U && std::endian::native == std::endian::little) {
    swap_bytes16(out.data, out.data, out.total() * out.channels());
  }
  scale_samples(out, header.maxval);
}

template <class Source>
void read_plain(Source& source, const NetpbmHeader& header, cv::Mat& out, const std::string& what) {
  const std::uint64_t expected = out.total() * out.channels();
  const bool wide = out.depth() == CV_16U;
  for (std::uint64_t i = 0; i < expected; ++i) {
    int c = source.peek();
    while (c >= 0 && (is_netpbm_space(c) || c == '#')) {
      source.get();
      if (c == '#') {
        while ((c = source.get()) >= 0 && c != '\n' && c != '\r') {
        }
      }
      c = source.peek();
    }
    if (c < 0) {
      truncated(what, expected, i, "samples");
    }
    unsigned value = 0;
    if (header.magic == '1') {
      if (c != '0' && c != '1') {
        throw Error(what + " has a bad PBM sample " + shown(c));
      }
      source.get();
      value = c == '1' ? 0 : 255;
    } else {
      if (!is_digit(c)) {
        throw Error(what + " has a bad netpbm sample starting with " + shown(c));
      }
      for (; is_digit(c = source.peek()); source.get()) {
        value = value * 10 + static_cast<unsigned>(c - '0');
        if (value > static_cast<unsigned>(header.maxval)) {
          throw Error(what + " has a sample above its maxval " + std::to_string(header.maxval));
        }
      }
    }
    if (wide) {
      reinterpret_cast<std::uint16_t*>(out.data)[i] = static_cast<std::uint16_t>(value);
    } else {
      out.data[i] = static_cast<unsigned char>(value);
    }
  }
  if (header.magic != '1') {
    scale_samples(out, header.maxval);
  }
}

}  // namespace

Format NetpbmHeader::format() const {
  if (magic == '7') {
    return Format::pam;
  }
  if (magic == 'f' || magic == 'F') {
    return Format::pfm;
  }
  return Format::pnm;
}

int NetpbmHeader::type() const {
  if (format() == Format::pfm) {
    return CV_MAKETYPE(CV_32F, channels);
  }
  return CV_MAKETYPE(maxval < 256 ? CV_8U : CV_16U, channels);
}

std::uint64_t NetpbmHeader::raster_bytes() const {
  const std::uint64_t w = static_cast<std::uint64_t>(width);
  const std::uint64_t h = static_cast<std::uint64_t>(height);
  if (magic == '4') {
    return (w + 7) / 8 * h;
  }
  const std::uint64_t sample = format() == Format::pfm ? 4 : maxval < 256 ? 1 : 2;
  return w * h * static_cast<std::uint64_t>(channels) * sample;
}

template <class Source>
void read_netpbm(Source& source, cv::Mat& out, NetpbmHeader& header, const Limits& limits,
                 const std::string& what) {
  read_netpbm_header(source, header, what);
  check_pixel_limit(static_cast<std::uint64_t>(header.width),
                    static_cast<std::uint64_t>(header.height), limits, what);
  prepare_image(out, header.height, header.width, header.type());
  if (header.plain()) {
    read_plain(source, header, out, what);
  } else {
    read_binary(source, header, out, what);
  }
}

template void read_netpbm(MemorySource&, cv::Mat&, NetpbmHeader&, const Limits&,
                          const std::string&);
template void read_netpbm(ByteInput&, cv::Mat&, NetpbmHeader&, const Limits&, const std::string&);

std::size_t decode_netpbm(ByteSpan bytes, cv::Mat& out, NetpbmHeader& header, const Limits& limits,
                          const std::string& what) {
  MemorySource source(bytes);
  read_netpbm(source, out, header, limits, what);
  return source.position();
}

void write_netpbm(const std::string& header, const cv::Mat& image, std::string& out) {
  const std::size_t row_bytes = image.cols * image.elemSize();
  out.clear();
  out.reserve(header.size() + row_bytes * image.rows);
  out += header;
  const std::size_t start = out.size();
  out.resize(start + row_bytes * image.rows);
  auto* target = reinterpret_cast<unsigned char*>(out.data()) + start;
  const bool swap = image.depth() == CV_16U && std::endian::native == std::endian::little;
  if (image.isContinuous() && !swap) {
    std::memcpy(target, image.data, row_bytes * image.rows);
    return;
  }
  for (int y = 0; y < image.rows; ++y, target += row_bytes) {
    if (swap) {
      swap_bytes16(image.ptr(y), target, row_bytes / 2);
    } else {
      std::memcpy(target, image.ptr(y), row_bytes);
    }
  }
}

}  // namespace eq::io
