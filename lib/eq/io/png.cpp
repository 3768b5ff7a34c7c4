#include "eq/io/png.hpp"

#include <png.h>
#include <zlib.h>

#include <algorithm>
#include <bit>
#include <csetjmp>
#include <cstring>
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

bool read_header(png_structp png, png_infop info, PngShape* shape) {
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

bool read_pixels(png_structp png, png_bytepp rows) {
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
  if (s->level == 1) {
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

}  // namespace

void decode_png(ByteSpan bytes, cv::Mat& out, const Limits& limits, const std::string& what) {
  if (bytes.size() < kSignatureBytes || png_sig_cmp(bytes.data(), 0, kSignatureBytes) != 0) {
    throw Error(what + " is not a PNG (it does not start with the PNG signature)");
  }
  // The IHDR chunk is first: check the size it announces before libpng allocates anything.
  if (bytes.size() >= 24 && std::memcmp(bytes.data() + 12, "IHDR", 4) == 0) {
    check_pixel_limit(load_be32(bytes.data() + 16), load_be32(bytes.data() + 20), limits, what);
  }
  PngContext context;
  context.data = bytes.data();
  context.size = bytes.size();
  ReadGuard guard(&context);
  PngShape shape;
  if (!read_header(guard.png(), guard.info(), &shape)) {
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
  if (!read_pixels(guard.png(), rows.data())) {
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
