#include "eq/io/frame_reader.hpp"

#include <algorithm>
#include <cstring>

#include "eq/error.hpp"
#include "eq/io/codec.hpp"
#include "eq/io/imgcodecs_plugin.hpp"
#include "eq/io/jpeg.hpp"
#include "eq/io/netpbm.hpp"
#include "eq/io/png.hpp"

namespace eq::io {
namespace {

constexpr unsigned char kPngSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
// The most a PNG chunk's buffer grows before its bytes have arrived.
constexpr std::size_t kPngReadPiece = std::size_t(1) << 20;

bool is_header_space(unsigned char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}

bool is_chunk_type(const unsigned char* type) {
  for (int i = 0; i < 4; ++i) {
    const unsigned char c = type[i];
    if (!((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z'))) {
      return false;
    }
  }
  return true;
}

// True when `head`, all that is left of the input, is the start of a PNG or netpbm frame.
bool cut_stream_frame(ByteSpan head) {
  if (head.size() < 8 && std::memcmp(head.data(), kPngSignature, head.size()) == 0) {
    return true;
  }
  if (head.size() >= 3 || head[0] != 'P') {
    return false;
  }
  return head.size() == 1 || std::strchr("1234567fF", head[1]) != nullptr;
}

}  // namespace

FrameReader::FrameReader(const std::string& path, const Limits& limits)
    : m_input(ByteInput::open(path)), m_limits(limits) {}

FrameReader::~FrameReader() = default;

std::string FrameReader::frame_name(int number) const {
  return "frame " + std::to_string(number) + " of " + name();
}

void FrameReader::skip_netpbm_whitespace() {
  for (;;) {
    if (m_input->available() == 0 && m_input->want(1) == 0) {
      return;
    }
    const unsigned char* data = m_input->data();
    std::size_t n = 0;
    while (n < m_input->available() && is_header_space(data[n])) {
      ++n;
    }
    m_input->consume(n);
    if (m_input->available() > 0) {
      return;
    }
  }
}

bool FrameReader::at_end() {
  if (m_whole_input_read) {
    return true;
  }
  if (m_after_netpbm) {
    skip_netpbm_whitespace();
  }
  return m_input->want(1) == 0;
}

void FrameReader::read_png_frame(const std::string& what) {
  m_bytes.clear();
  m_input->read(m_bytes.grow(sizeof kPngSignature), sizeof kPngSignature);
  for (bool first = true;; first = false) {
    unsigned char head[8];
    if (m_input->read(head, 8) < 8) {
      throw Error(what + " is truncated: the PNG data ends before its IEND chunk");
    }
    const std::uint32_t length = load_be32(head);
    const std::string type(reinterpret_cast<const char*>(head + 4), 4);
    if (!is_chunk_type(head + 4)) {
      throw Error(what + " is not a valid PNG: a chunk's type is bytes " +
                  hex_bytes(ByteSpan(head + 4, 4)));
    }
    if (length > 0x7fffffffu) {
      throw Error(what + " is not a valid PNG: chunk " + quote(type) + " claims " +
                  std::to_string(length) + " bytes");
    }
    if (first && (type != "IHDR" || length != 13)) {
      throw Error(what + " is not a valid PNG: its first chunk is not IHDR");
    }
    const std::size_t body = std::size_t(length) + 4;
    if (m_bytes.size() + 8 + body > m_limits.max_encoded_bytes) {
      throw Error(what + " is longer than the limit of " +
                  std::to_string(m_limits.max_encoded_bytes) + " bytes");
    }
    std::memcpy(m_bytes.grow(8), head, 8);
    const std::size_t offset = m_bytes.size();
    // The buffer grows as the bytes arrive, so a chunk that lies about its length (a cut or
    // hostile stream) costs no more memory than the bytes that are really there.
    std::size_t got = 0;
    while (got < body) {
      const std::size_t piece = std::min(body - got, kPngReadPiece);
      const std::size_t n = m_input->read(m_bytes.grow(piece), piece);
      got += n;
      if (n < piece) {
        m_bytes.truncate(offset + got);
        break;
      }
    }
    if (got < body) {
      throw Error(what + " is truncated: expected " + std::to_string(body) +
                  " bytes of PNG chunk " + quote(type) + ", got " + std::to_string(got));
    }
    if (first) {
      const unsigned char* ihdr = m_bytes.data() + offset;
      check_pixel_limit(load_be32(ihdr), load_be32(ihdr + 4), m_limits, what);
    }
    if (type == "IEND") {
      return;
    }
  }
}

void FrameReader::append_input(std::size_t count, const std::string& what, const char* inside) {
  if (m_bytes.size() + count > m_limits.max_encoded_bytes) {
    throw Error(what + " is longer than the limit of " +
                std::to_string(m_limits.max_encoded_bytes) + " bytes");
  }
  // Grown as the bytes arrive, so a length that lies costs no more than the bytes there are.
  std::size_t got = 0;
  while (got < count) {
    const std::size_t piece = std::min(count - got, kPngReadPiece);
    const std::size_t start = m_bytes.size();
    const std::size_t n = m_input->read(m_bytes.grow(piece), piece);
    m_bytes.truncate(start + n);
    got += n;
    if (n < piece) {
      throw Error(what + " is truncated: the JPEG data ends " + inside);
    }
  }
}

// A JPEG frame is read marker by marker (ITU T.81, B.1.1): SOI, then segments whose 2-byte
// length says their size, entropy-coded data after each SOS up to the next marker that is not
// a stuffed 0xff00 or a restart, and EOI. Nothing past EOI is read.
void FrameReader::read_jpeg_frame(const std::string& what) {
  m_bytes.clear();
  append_input(2, what, "inside its SOI marker");
  for (bool scan = false;;) {
    if (scan) {
      // Entropy-coded data: up to a 0xff that begins a marker.
      for (;;) {
        if (m_input->available() < 2 && m_input->want(2) < 2) {
          throw Error(what + " is truncated: the JPEG data ends inside a scan, before EOI");
        }
        const unsigned char* data = m_input->data();
        const std::size_t available = m_input->available();
        std::size_t n = 0;
        bool marker = false;
        while (n + 1 < available) {
          const auto* ff =
              static_cast<const unsigned char*>(std::memchr(data + n, 0xff, available - 1 - n));
          if (!ff) {
            n = available - 1;
            break;
          }
          n = std::size_t(ff - data);
          const unsigned char next = data[n + 1];
          if (next == 0x00 || (next >= 0xd0 && next <= 0xd7)) {
            n += 2;  // a stuffed 0xff or a restart marker: still the scan
            continue;
          }
          marker = true;
          break;
        }
        if (m_bytes.size() + n > m_limits.max_encoded_bytes) {
          throw Error(what + " is longer than the limit of " +
                      std::to_string(m_limits.max_encoded_bytes) + " bytes");
        }
        std::memcpy(m_bytes.grow(n), data, n);
        m_input->consume(n);
        if (marker) {
          break;
        }
      }
      scan = false;
    }
    // A marker: 0xff, any number of 0xff fill bytes, then its code.
    append_input(2, what, "before its EOI marker");
    unsigned char* marker = m_bytes.data() + m_bytes.size() - 2;
    if (marker[0] != 0xff) {
      throw Error(what + " is not a valid JPEG: bytes " + hex_bytes(ByteSpan(marker, 2)) +
                  " where a marker should be");
    }
    while (m_bytes.data()[m_bytes.size() - 1] == 0xff) {
      append_input(1, what, "inside a marker");
    }
    const unsigned char code = m_bytes.data()[m_bytes.size() - 1];
    if (code == 0xd9) {
      return;  // EOI
    }
    if (code == 0x01 || (code >= 0xd0 && code <= 0xd8)) {
      if (code == 0xd8) {
        throw Error(what + " is not a valid JPEG: a second SOI before EOI");
      }
      continue;  // markers without a length
    }
    append_input(2, what, "inside a segment's length");
    const unsigned char* length_bytes = m_bytes.data() + m_bytes.size() - 2;
    const std::size_t length = std::size_t(length_bytes[0]) << 8 | length_bytes[1];
    if (length < 2) {
      throw Error(what + " is not a valid JPEG: a segment claims " + std::to_string(length) +
                  " bytes");
    }
    append_input(length - 2, what, "inside a segment");
    scan = code == 0xda;  // SOS: entropy-coded data follows its header
  }
}

std::optional<Format> FrameReader::peek_format() {
  if (m_whole_input_read) {
    return std::nullopt;
  }
  if (m_after_netpbm) {
    skip_netpbm_whitespace();
  }
  if (m_input->want(1) == 0) {
    return std::nullopt;
  }
  // Only as many bytes as the first one says the magic needs: a closed loop's next frame is
  // not there yet, and the smallest netpbm frame is shorter than a PNG signature.
  const unsigned char first = m_input->data()[0];
  m_input->want(first == 'P' || first == 0xff ? 3 : sizeof kPngSignature);
  const Format format = sniff_format(ByteSpan(m_input->data(), m_input->available()));
  if (format == Format::other && m_after_jpeg) {
    // Bytes after a JPEG's end that start no frame are the rest of its file (an appended
    // preview or a camera's trailer), which JPEG decoders ignore too.
    m_bytes.clear();
    m_input->read_to_end(m_bytes, m_limits.max_encoded_bytes, frame_name(m_frames));
    m_bytes.clear();
    m_whole_input_read = true;
    return std::nullopt;
  }
  return format;
}

std::optional<UndecodedFrame> FrameReader::next_undecoded() {
  const std::optional<Format> format = peek_format();
  if (format != Format::png) {
    std::optional<Frame> frame = next();
    if (!frame) {
      return std::nullopt;
    }
    return UndecodedFrame{std::move(*frame), {}, frame_name(m_frames), m_limits};
  }
  const int number = m_frames + 1;
  UndecodedFrame undecoded;
  undecoded.what = frame_name(number);
  undecoded.limits = m_limits;
  m_after_netpbm = false;
  m_after_jpeg = false;
  read_png_frame(undecoded.what);
  std::swap(undecoded.png, m_bytes);  // the task keeps the bytes; the reader starts a new buffer
  ++m_frames;
  return undecoded;
}

void UndecodedFrame::decode() {
  if (png.size() == 0) {
    return;
  }
  decode_png(png.span(), frame.image, limits, what);
  png = ByteBuffer();
}

std::optional<Frame> FrameReader::next() {
  const std::optional<Format> format = peek_format();
  if (!format) {
    return std::nullopt;
  }
  const int number = m_frames + 1;
  const std::string what = frame_name(number);
  const ByteSpan head(m_input->data(), m_input->available());
  Frame frame;
  frame.format = *format;
  m_after_netpbm = false;
  m_after_jpeg = frame.format == Format::jpeg;
  switch (frame.format) {
    case Format::png:
      read_png_frame(what);
      decode_png(m_bytes.span(), m_image, m_limits, what);
      break;
    case Format::pnm:
    case Format::pam:
    case Format::pfm: {
      NetpbmHeader header;
      read_netpbm(*m_input, m_image, header, m_limits, what);
      frame.tuple_type = std::move(header.tuple_type);
      m_after_netpbm = true;
      break;
    }
    case Format::jpeg:
      read_jpeg_frame(what);
      decode_jpeg(m_bytes.span(), m_image, m_limits, what);
      break;
    case Format::other: {
      if (head.size() < sizeof kPngSignature && cut_stream_frame(head)) {
        throw Error(what + " is truncated: it ends inside its header");
      }
      // Any other image is the whole rest of the input: a single image.
      const std::string& whole = number == 1 ? name() : what;
      m_bytes.clear();
      m_input->read_to_end(m_bytes, m_limits.max_encoded_bytes, whole);
      m_whole_input_read = true;
      decode_other(m_bytes.span(), m_image, m_limits, whole);
      break;
    }
  }
  ++m_frames;
  frame.image = m_image;
  return frame;
}

Frame decode_image(ByteSpan bytes, const Limits& limits, const std::string& what) {
  if (bytes.empty()) {
    throw Error(what + " is empty");
  }
  Frame frame;
  frame.format = sniff_format(bytes);
  switch (frame.format) {
    case Format::png:
      decode_png(bytes, frame.image, limits, what);
      break;
    case Format::jpeg:
      decode_jpeg(bytes, frame.image, limits, what);
      break;
    case Format::pnm:
    case Format::pam:
    case Format::pfm: {
      NetpbmHeader header;
      decode_netpbm(bytes, frame.image, header, limits, what);
      frame.tuple_type = std::move(header.tuple_type);
      break;
    }
    case Format::other:
      decode_other(bytes, frame.image, limits, what);
      break;
  }
  return frame;
}

Frame read_image_file(const std::string& path, const Limits& limits) {
  FrameReader reader(path, limits);
  auto frame = reader.next();
  if (!frame) {
    throw Error(reader.name() + " is empty: it holds no image");
  }
  if (!reader.at_end()) {
    const ByteSpan rest(reader.m_input->data(), reader.m_input->want(8));
    const Format next = sniff_format(rest);
    if (next == Format::png || next == Format::pnm || next == Format::pam || next == Format::pfm) {
      throw Error(reader.name() +
                  " holds more than one image (a stream of frames); read it as a frame stream");
    }
    throw Error(reader.name() + " has unexpected bytes after its image (starting with bytes " +
                hex_bytes(rest) + ")");
  }
  return std::move(*frame);
}

}  // namespace eq::io
