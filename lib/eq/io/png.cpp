#include "eq/io/png.hpp"

#include <libdeflate.h>
#include <png.h>
#include <zlib.h>

#include <algorithm>
#include <bit>
#include <csetjmp>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <new>
#include <vector>

#include "eq/error.hpp"
#include "eq/io/codec.hpp"

namespace eq::io {
namespace {

// libpng reports errors by longjmp. Every function that calls libpng and may jump back holds
// only trivially destructible locals, so no C++ destructor is ever skipped.
struct PngContext {
  const unsigned char* data = nullptr;
  std::size_t size = 0;
  std::size_t position = 0;
  bool truncated = false;
  bool out_of_memory = false;
  bool damaged = false;
  std::string* out = nullptr;
  char message[256] = {};
};

constexpr std::size_t kSignatureBytes = 8;

void on_error(png_structp png, png_const_charp message) {
  auto* context = static_cast<PngContext*>(png_get_error_ptr(png));
  std::snprintf(context->message, sizeof context->message, "%s", message);
  png_longjmp(png, 1);
}

// libpng 1.6 reports damage found once the rows are decoded (a wrong Adler-32 checksum, extra
// data) as "benign" warnings on reading; damage to the pixel data is an error here. Warnings
// about ancillary chunks (a dubious iCCP profile, say) stay harmless.
void on_warning(png_structp png, png_const_charp message) {
  auto* context = static_cast<PngContext*>(png_get_error_ptr(png));
  if (std::strncmp(message, "IDAT", 4) == 0 && !context->damaged) {
    context->damaged = true;
    std::snprintf(context->message, sizeof context->message, "%s", message);
  }
}

void read_bytes(png_structp png, png_bytep target, std::size_t count) {
  auto* context = static_cast<PngContext*>(png_get_io_ptr(png));
  if (count > context->size - context->position) {
    context->truncated = true;
    png_error(png, "the data ends before the image does");
  }
  std::memcpy(target, context->data + context->position, count);
  context->position += count;
}

void write_bytes(png_structp png, png_bytep data, std::size_t count) {
  auto* context = static_cast<PngContext*>(png_get_io_ptr(png));
  bool failed = false;
  try {
    context->out->append(reinterpret_cast<const char*>(data), count);
  } catch (...) {
    failed = true;
  }
  if (failed) {
    context->out_of_memory = true;
    png_error(png, "out of memory");
  }
}

void flush_bytes(png_structp) {}

struct PngShape {
  png_uint_32 width = 0;
  png_uint_32 height = 0;
  int bit_depth = 0;
  int color_type = 0;
  int channels = 0;
};

bool read_png_header(png_structp png, png_infop info, PngShape* shape) {
  if (setjmp(png_jmpbuf(png))) {
    return false;
  }
  png_set_user_limits(png, PNG_UINT_31_MAX, PNG_UINT_31_MAX);
  png_read_info(png, info);
  int interlace = 0;
  png_get_IHDR(png, info, &shape->width, &shape->height, &shape->bit_depth, &shape->color_type,
               &interlace, nullptr, nullptr);
  return true;
}

bool set_up_transforms(png_structp png, png_infop info, PngShape* shape) {
  if (setjmp(png_jmpbuf(png))) {
    return false;
  }
  if (shape->color_type == PNG_COLOR_TYPE_PALETTE) {
    png_set_palette_to_rgb(png);
  }
  if ((shape->color_type & PNG_COLOR_MASK_COLOR) == 0 && shape->bit_depth < 8) {
    png_set_expand_gray_1_2_4_to_8(png);
  }
  if (png_get_valid(png, info, PNG_INFO_tRNS)) {
    png_set_tRNS_to_alpha(png);
  }
  if (shape->bit_depth == 16 && std::endian::native == std::endian::little) {
    png_set_swap(png);
  }
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  shape->channels = png_get_channels(png, info);
  shape->bit_depth = png_get_bit_depth(png, info);
  return true;
}

bool read_png_pixels(png_structp png, png_bytepp rows) {
  if (setjmp(png_jmpbuf(png))) {
    return false;
  }
  png_read_image(png, rows);
  png_read_end(png, nullptr);
  return true;
}

struct PngSettings {
  png_uint_32 width;
  png_uint_32 height;
  int bit_depth;
  int color_type;
  int level;
};

bool write_png(png_structp png, png_infop info, const PngSettings* s, png_bytepp rows) {
  if (setjmp(png_jmpbuf(png))) {
    return false;
  }
  png_set_IHDR(png, info, s->width, s->height, s->bit_depth, s->color_type, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  if (s->level == 1) {  // the fast setting, for images too large for encode_png_fast
    png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
    png_set_compression_level(png, Z_BEST_SPEED);
    png_set_compression_strategy(png, Z_RLE);
  } else if (s->level == 0) {
    png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_NONE);
    png_set_compression_level(png, Z_NO_COMPRESSION);
  } else {
    png_set_compression_level(png, s->level);
  }
  png_set_compression_buffer_size(png, 1 << 16);
  png_write_info(png, info);
  if (s->bit_depth == 16 && std::endian::native == std::endian::little) {
    png_set_swap(png);
  }
  png_write_image(png, rows);
  png_write_end(png, nullptr);
  return true;
}

class ReadGuard {
 public:
  explicit ReadGuard(PngContext* context)
      : m_png(png_create_read_struct(PNG_LIBPNG_VER_STRING, context, on_error, on_warning)),
        m_info(m_png ? png_create_info_struct(m_png) : nullptr) {
    if (m_info == nullptr) {
      throw std::bad_alloc();
    }
    png_set_read_fn(m_png, context, read_bytes);
  }
  ~ReadGuard() { png_destroy_read_struct(&m_png, &m_info, nullptr); }
  ReadGuard(const ReadGuard&) = delete;
  ReadGuard& operator=(const ReadGuard&) = delete;
  png_structp png() const { return m_png; }
  png_infop info() const { return m_info; }

 private:
  png_structp m_png;
  png_infop m_info;
};

class WriteGuard {
 public:
  explicit WriteGuard(PngContext* context)
      : m_png(png_create_write_struct(PNG_LIBPNG_VER_STRING, context, on_error, on_warning)),
        m_info(m_png ? png_create_info_struct(m_png) : nullptr) {
    if (m_info == nullptr) {
      throw std::bad_alloc();
    }
    png_set_write_fn(m_png, context, write_bytes, flush_bytes);
  }
  ~WriteGuard() { png_destroy_write_struct(&m_png, &m_info); }
  WriteGuard(const WriteGuard&) = delete;
  WriteGuard& operator=(const WriteGuard&) = delete;
  png_structp png() const { return m_png; }
  png_infop info() const { return m_info; }

 private:
  png_structp m_png;
  png_infop m_info;
};

[[noreturn]] void fail(const PngContext& context, const std::string& what) {
  if (context.truncated) {
    throw Error(what + " is truncated: the PNG data ends before its IEND chunk");
  }
  throw Error(what + " is not a valid PNG: " + context.message);
}

// Levels 1 and 0, without libpng (for images whose filtered rows fit kFastMaxBytes). Level 1:
// every row gets the Sub filter (each byte minus the byte one pixel to its left), the rows are
// compressed in one call by libdeflate at its level 1, and the chunks IHDR, IDAT, IEND are
// written around them. On a 224x224 RGB photo libdeflate takes 1.1 ms where zlib's Z_RLE took
// 2.0 ms, for the same size, and libpng's per-row filtering is gone. Level 0: the rows
// unfiltered, in stored deflate blocks (libdeflate's level 0), so a copy and two checksums.
struct CompressorFree {
  void operator()(libdeflate_compressor* c) const { libdeflate_free_compressor(c); }
};

// libdeflate's compressor at `level` (0 or 1).
libdeflate_compressor& fast_compressor(int level) {
  // One per thread and level, kept: allocating one costs more than compressing a small frame.
  thread_local std::unique_ptr<libdeflate_compressor, CompressorFree> compressors[2];
  auto& compressor = compressors[level == 0 ? 0 : 1];
  if (!compressor) {
    compressor.reset(libdeflate_alloc_compressor(level == 0 ? 0 : 1));
    if (!compressor) {
      throw std::bad_alloc();
    }
  }
  return *compressor;
}

void put_be32(unsigned char* at, std::uint32_t v) {
  at[0] = static_cast<unsigned char>(v >> 24);
  at[1] = static_cast<unsigned char>(v >> 16);
  at[2] = static_cast<unsigned char>(v >> 8);
  at[3] = static_cast<unsigned char>(v);
}

// Completes the chunk of `type` at out[at] whose `size` data bytes are already at out[at + 8]: its
// length and type before them, its CRC (of type and data) after them.
void seal_chunk(std::string& out, std::size_t at, const char* type, std::size_t size) {
  auto* base = reinterpret_cast<unsigned char*>(out.data());
  put_be32(base + at, static_cast<std::uint32_t>(size));
  std::memcpy(base + at + 4, type, 4);
  put_be32(base + at + 8 + size,
           static_cast<std::uint32_t>(libdeflate_crc32(0, base + at + 4, size + 4)));
}

// The rows of `image`, each a filter byte and the row's bytes, 16-bit samples big-endian as PNG
// stores them: Sub-filtered (filter 1), or as they are (filter 0) when `sub` is false.
std::vector<unsigned char> filtered_rows(const cv::Mat& image, bool sub) {
  const std::size_t pixel = image.elemSize();
  const std::size_t stride = pixel * static_cast<std::size_t>(image.cols);
  const bool swap = image.depth() == CV_16U && std::endian::native == std::endian::little;
  std::vector<unsigned char> filtered((stride + 1) * static_cast<std::size_t>(image.rows));
  std::vector<unsigned char> big_endian(swap ? stride : 0);
  unsigned char* to = filtered.data();
  for (int y = 0; y < image.rows; ++y) {
    const unsigned char* row = image.ptr(y);
    if (swap) {
      for (std::size_t i = 0; i < stride; i += 2) {
        big_endian[i] = row[i + 1];
        big_endian[i + 1] = row[i];
      }
      row = big_endian.data();
    }
    if (!sub) {
      *to++ = 0;  // None
      std::memcpy(to, row, stride);
      to += stride;
      continue;
    }
    *to++ = 1;  // Sub
    std::memcpy(to, row, std::min(pixel, stride));
    for (std::size_t i = pixel; i < stride; ++i) {
      to[i] = static_cast<unsigned char>(row[i] - row[i - pixel]);
    }
    to += stride;
  }
  return filtered;
}

// The filtered rows of images up to this size are compressed in one piece; the result, at most
// a little larger, then fits the 2^31 - 1 bytes of one IDAT chunk.
constexpr std::size_t kFastMaxBytes = std::size_t{1} << 30;

bool fits_encode_png_fast(const cv::Mat& image) {
  return (image.elemSize() * static_cast<std::size_t>(image.cols) + 1) *
             static_cast<std::size_t>(image.rows) <=
         kFastMaxBytes;
}

// Level 1 (Sub filter, libdeflate level 1) or level 0 (no filter, stored: libdeflate level 0).
void encode_png_fast(const cv::Mat& image, int level, int bit_depth, int color_type,
                     std::string& out) {
  static constexpr unsigned char kSignature[] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  const std::vector<unsigned char> filtered = filtered_rows(image, level != 0);
  libdeflate_compressor& compressor = fast_compressor(level);
  const std::size_t bound = libdeflate_zlib_compress_bound(&compressor, filtered.size());
  constexpr std::size_t kIhdr = 13;
  const std::size_t idat_at = sizeof kSignature + 12 + kIhdr;
  out.resize(idat_at + 12 + bound + 12);
  auto* base = reinterpret_cast<unsigned char*>(out.data());
  std::memcpy(base, kSignature, sizeof kSignature);
  unsigned char* ihdr = base + sizeof kSignature + 8;
  put_be32(ihdr, static_cast<std::uint32_t>(image.cols));
  put_be32(ihdr + 4, static_cast<std::uint32_t>(image.rows));
  ihdr[8] = static_cast<unsigned char>(bit_depth);
  ihdr[9] = static_cast<unsigned char>(color_type);
  ihdr[10] = ihdr[11] = ihdr[12] = 0;  // deflate, adaptive filtering, not interlaced
  seal_chunk(out, sizeof kSignature, "IHDR", kIhdr);
  const std::size_t compressed = libdeflate_zlib_compress(
      &compressor, filtered.data(), filtered.size(), base + idat_at + 8, bound);
  if (compressed == 0) {
    throw Error("encoding a PNG failed: libdeflate had no room for the compressed data");
  }
  seal_chunk(out, idat_at, "IDAT", compressed);
  const std::size_t iend_at = idat_at + 12 + compressed;
  seal_chunk(out, iend_at, "IEND", 0);
  out.resize(iend_at + 12);
}

// The common PNG without libpng: 8- or 16-bit gray, gray+alpha, RGB or RGBA, not interlaced,
// no palette and no tRNS chunk. The IDAT data is inflated by libdeflate in one call (2-3 times
// as fast as zlib's inflate here) and unfiltered in place. Every chunk's CRC, the zlib stream's
// Adler-32, its exact length and the IEND chunk are checked. Anything else, or any damage, makes
// it return false, and decode_png then reads the file with libpng, which decodes it or reports
// what is wrong exactly as before; so this path changes the speed, never the outcome.
struct DecompressorFree {
  void operator()(libdeflate_decompressor* d) const { libdeflate_free_decompressor(d); }
};

libdeflate_decompressor& fast_decompressor() {
  thread_local std::unique_ptr<libdeflate_decompressor, DecompressorFree> decompressor(
      libdeflate_alloc_decompressor());
  if (!decompressor) {
    throw std::bad_alloc();
  }
  return *decompressor;
}

// The Paeth predictor of a (left), b (up) and c (up-left), with p - a, p - b and p - c of the
// PNG specification written out (p = a + b - c), so that it compiles to conditional moves.
unsigned char paeth(int a, int b, int c) {
  const int pa = std::abs(b - c);
  const int pb = std::abs(a - c);
  const int pc = std::abs(a + b - 2 * c);
  const int ab = pa <= pb ? a : b;
  return static_cast<unsigned char>(std::min(pa, pb) <= pc ? ab : c);
}

// Undoes the filter of each of `rows` rows of `stride` bytes (each after its filter byte) in
// place. False for an unknown filter type.
bool unfilter(unsigned char* data, std::size_t stride, std::size_t rows, std::size_t pixel) {
  const std::vector<unsigned char> zeros(stride, 0);
  const unsigned char* up = zeros.data();
  for (std::size_t y = 0; y < rows; ++y) {
    unsigned char* row = data + y * (stride + 1) + 1;
    const std::size_t left = std::min(pixel, stride);
    switch (row[-1]) {
      case 0:
        break;
      case 1:
        for (std::size_t i = pixel; i < stride; ++i)
          row[i] = static_cast<unsigned char>(row[i] + row[i - pixel]);
        break;
      case 2:
        for (std::size_t i = 0; i < stride; ++i)
          row[i] = static_cast<unsigned char>(row[i] + up[i]);
        break;
      case 3:
        for (std::size_t i = 0; i < left; ++i)
          row[i] = static_cast<unsigned char>(row[i] + (up[i] >> 1));
        for (std::size_t i = pixel; i < stride; ++i)
          row[i] = static_cast<unsigned char>(row[i] + ((row[i - pixel] + up[i]) >> 1));
        break;
      case 4:
        for (std::size_t i = 0; i < left; ++i)
          row[i] = static_cast<unsigned char>(row[i] + up[i]);
        for (std::size_t i = pixel; i < stride; ++i)
          row[i] = static_cast<unsigned char>(row[i] + paeth(row[i - pixel], up[i], up[i - pixel]));
        break;
      default:
        return false;
    }
    up = row;
  }
  return true;
}

bool decode_png_fast(ByteSpan bytes, cv::Mat& out) {
  const unsigned char* p = bytes.data();
  const std::size_t size = bytes.size();
  std::size_t at = kSignatureBytes;
  // IHDR: width, height, bit depth, colour type, compression, filter, interlace.
  if (size < at + 25 || load_be32(p + at) != 13 || std::memcmp(p + at + 4, "IHDR", 4) != 0 ||
      libdeflate_crc32(0, p + at + 4, 17) != load_be32(p + at + 21)) {
    return false;
  }
  const unsigned char* ihdr = p + at + 8;
  const std::uint32_t width = load_be32(ihdr);
  const std::uint32_t height = load_be32(ihdr + 4);
  const int bit_depth = ihdr[8];
  const int color_type = ihdr[9];
  static constexpr int kChannels[] = {1, 0, 3, 0, 2, 0, 4};  // by colour type; 0: not here
  if (width == 0 || height == 0 || width > PNG_UINT_31_MAX || height > PNG_UINT_31_MAX ||
      (bit_depth != 8 && bit_depth != 16) || color_type > 6 || kChannels[color_type] == 0 ||
      ihdr[10] != 0 || ihdr[11] != 0 || ihdr[12] != 0) {
    return false;
  }
  at += 25;
  // The chunks up to IEND: IDATs in one run, ancillary chunks skipped, anything else refused.
  std::vector<ByteSpan> idat;
  bool idat_done = false;
  bool ended = false;
  while (!ended) {
    if (size - at < 12) {
      return false;
    }
    const std::uint32_t length = load_be32(p + at);
    if (length > PNG_UINT_31_MAX || size - at - 12 < length ||
        libdeflate_crc32(0, p + at + 4, length + 4) != load_be32(p + at + 8 + length)) {
      return false;
    }
    const unsigned char* type = p + at + 4;
    const bool is_idat = std::memcmp(type, "IDAT", 4) == 0;
    if (is_idat) {
      if (idat_done) {
        return false;
      }
      idat.emplace_back(p + at + 8, length);
    } else {
      idat_done = !idat.empty();
      ended = std::memcmp(type, "IEND", 4) == 0;
      const bool critical = (type[0] & 0x20) == 0;
      // libpng refuses chunk names that are not letters, and ancillary chunks of more than
      // 8,000,000 bytes (its default chunk limit); they go to libpng too.
      const bool letters = std::all_of(type, type + 4, [](unsigned char c) {
        return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z');
      });
      if (!letters || length > 8000000 || std::memcmp(type, "tRNS", 4) == 0 ||
          (critical && !ended)) {
        return false;
      }
    }
    at += 12 + std::size_t{length};
  }
  if (idat.empty()) {
    return false;
  }
  std::vector<unsigned char> joined;
  ByteSpan compressed = idat.front();
  if (idat.size() > 1) {
    for (const ByteSpan& piece : idat) {
      joined.insert(joined.end(), piece.begin(), piece.end());
    }
    compressed = ByteSpan(joined.data(), joined.size());
  }
  const int channels = kChannels[color_type];
  const std::size_t pixel = static_cast<std::size_t>(channels * bit_depth / 8);
  const std::size_t stride = pixel * width;
  std::vector<unsigned char> filtered((stride + 1) * height);
  std::size_t consumed = 0;
  if (libdeflate_zlib_decompress_ex(&fast_decompressor(), compressed.data(), compressed.size(),
                                    filtered.data(), filtered.size(), &consumed,
                                    nullptr) != LIBDEFLATE_SUCCESS ||
      consumed != compressed.size() || !unfilter(filtered.data(), stride, height, pixel)) {
    return false;
  }
  const int depth = bit_depth == 16 ? CV_16U : CV_8U;
  prepare_image(out, static_cast<int>(height), static_cast<int>(width),
                CV_MAKETYPE(depth, channels));
  const bool swap = bit_depth == 16 && std::endian::native == std::endian::little;
  for (std::size_t y = 0; y < height; ++y) {
    const unsigned char* row = filtered.data() + y * (stride + 1) + 1;
    unsigned char* to = out.ptr(static_cast<int>(y));
    if (!swap) {
      std::memcpy(to, row, stride);
      continue;
    }
    for (std::size_t i = 0; i < stride; i += 2) {
      to[i] = row[i + 1];
      to[i + 1] = row[i];
    }
  }
  return true;
}

}  // namespace

void decode_png(ByteSpan bytes, cv::Mat& out, const Limits& limits, const std::string& what) {
  if (bytes.size() < kSignatureBytes || png_sig_cmp(bytes.data(), 0, kSignatureBytes) != 0) {
    throw Error(what + " is not a PNG (it does not start with the PNG signature)");
  }
  // The IHDR chunk is first: check the size it announces before libpng allocates anything.
  if (bytes.size() >= 24 && std::memcmp(bytes.data() + 12, "IHDR", 4) == 0) {
    check_pixel_limit(load_be32(bytes.data() + 16), load_be32(bytes.data() + 20), limits, what);
  }
  if (decode_png_fast(bytes, out)) {
    return;
  }
  PngContext context;
  context.data = bytes.data();
  context.size = bytes.size();
  ReadGuard guard(&context);
  PngShape shape;
  if (!read_png_header(guard.png(), guard.info(), &shape)) {
    fail(context, what);
  }
  check_pixel_limit(shape.width, shape.height, limits, what);
  if (!set_up_transforms(guard.png(), guard.info(), &shape)) {
    fail(context, what);
  }
  const int depth = shape.bit_depth == 16 ? CV_16U : CV_8U;
  prepare_image(out, static_cast<int>(shape.height), static_cast<int>(shape.width),
                CV_MAKETYPE(depth, shape.channels));
  std::vector<png_bytep> rows(shape.height);
  for (png_uint_32 y = 0; y < shape.height; ++y) {
    rows[y] = out.ptr(static_cast<int>(y));
  }
  // A benign warning about the pixel data (see on_warning) is damage too.
  if (!read_png_pixels(guard.png(), rows.data()) || context.damaged) {
    fail(context, what);
  }
}

void encode_png(const cv::Mat& image, int level, std::string& out) {
  check_can_hold(Format::png, image);
  static constexpr int kColorTypes[] = {PNG_COLOR_TYPE_GRAY, PNG_COLOR_TYPE_GRAY_ALPHA,
                                        PNG_COLOR_TYPE_RGB, PNG_COLOR_TYPE_RGB_ALPHA};
  const PngSettings settings{static_cast<png_uint_32>(image.cols),
                             static_cast<png_uint_32>(image.rows), image.depth() == CV_16U ? 16 : 8,
                             kColorTypes[image.channels() - 1], std::clamp(level, 0, 9)};
  if (settings.level <= 1 && fits_encode_png_fast(image)) {
    encode_png_fast(image, settings.level, settings.bit_depth, settings.color_type, out);
    return;
  }
  std::vector<png_bytep> rows(static_cast<std::size_t>(image.rows));
  for (int y = 0; y < image.rows; ++y) {
    rows[y] = const_cast<png_bytep>(image.ptr(y));
  }
  out.clear();
  out.reserve(image.total() * image.elemSize() / 2 + 1024);
  PngContext context;
  context.out = &out;
  WriteGuard guard(&context);
  if (!write_png(guard.png(), guard.info(), &settings, rows.data())) {
    if (context.out_of_memory) {
      throw std::bad_alloc();
    }
    throw Error(std::string("encoding a PNG failed: ") + context.message);
  }
}

}  // namespace eq::io
