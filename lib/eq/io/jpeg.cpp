#include "eq/io/jpeg.hpp"

// clang-format off
#include <cstddef>
#include <cstdio>
#include <jpeglib.h>
#include <jerror.h>
// clang-format on

#include <algorithm>
#include <csetjmp>
#include <cstdlib>
#include <memory>
#include <vector>

#include "eq/error.hpp"
#include "eq/io/codec.hpp"

namespace eq::io {
namespace {

// libjpeg reports errors through error_exit, which must not return: it longjmps back into the
// function that called libjpeg. Those functions hold only trivially destructible locals.
struct JpegErrors {
  jpeg_error_mgr manager;
  std::jmp_buf jump;
  bool premature_end = false;
  char message[JMSG_LENGTH_MAX] = {};
};

void on_error_exit(j_common_ptr info) {
  auto* errors = reinterpret_cast<JpegErrors*>(info->err);
  (*info->err->format_message)(info, errors->message);
  std::longjmp(errors->jump, 1);
}

void on_message(j_common_ptr info, int level) {
  // Warnings (level -1) are not printed; the one that means truncated data is remembered.
  if (level < 0 && info->err->msg_code == JWRN_JPEG_EOF) {
    reinterpret_cast<JpegErrors*>(info->err)->premature_end = true;
  }
}

void on_output(j_common_ptr) {}

void set_up(JpegErrors& errors) {
  jpeg_std_error(&errors.manager);
  errors.manager.error_exit = on_error_exit;
  errors.manager.emit_message = on_message;
  errors.manager.output_message = on_output;
}

struct JpegShape {
  unsigned width = 0;
  unsigned height = 0;
  int components = 0;
  J_COLOR_SPACE space = JCS_UNKNOWN;
};

bool read_jpeg_header(jpeg_decompress_struct* info, JpegErrors* errors, const unsigned char* data,
                      std::size_t size, JpegShape* shape) {
  if (setjmp(errors->jump)) {
    return false;
  }
  jpeg_create_decompress(info);
  jpeg_mem_src(info, data, static_cast<unsigned long>(size));
  jpeg_read_header(info, TRUE);
  shape->width = info->image_width;
  shape->height = info->image_height;
  shape->components = info->num_components;
  shape->space = info->jpeg_color_space;
  return true;
}

bool read_jpeg_pixels(jpeg_decompress_struct* info, JpegErrors* errors, J_COLOR_SPACE space,
                      unsigned char** rows, std::size_t* trailing_bytes, bool* another_image) {
  if (setjmp(errors->jump)) {
    return false;
  }
  info->out_color_space = space;
  jpeg_start_decompress(info);
  while (info->output_scanline < info->output_height) {
    jpeg_read_scanlines(info, rows + info->output_scanline,
                        info->output_height - info->output_scanline);
  }
  jpeg_finish_decompress(info);
  const std::size_t rest = info->src->bytes_in_buffer;
  const unsigned char* next = info->src->next_input_byte;
  *trailing_bytes = rest;
  *another_image = rest >= 3 && next[0] == 0xff && next[1] == 0xd8 && next[2] == 0xff;
  return true;
}

struct JpegSettings {
  int width;
  int height;
  int components;
  J_COLOR_SPACE space;
  int quality;
};

bool write_jpeg(jpeg_compress_struct* info, JpegErrors* errors, const JpegSettings* s,
                unsigned char** rows, unsigned char** buffer, unsigned long* size) {
  if (setjmp(errors->jump)) {
    return false;
  }
  jpeg_create_compress(info);
  jpeg_mem_dest(info, buffer, size);
  info->image_width = static_cast<JDIMENSION>(s->width);
  info->image_height = static_cast<JDIMENSION>(s->height);
  info->input_components = s->components;
  info->in_color_space = s->space;
  jpeg_set_defaults(info);
  jpeg_set_quality(info, s->quality, TRUE);
  jpeg_start_compress(info, TRUE);
  while (info->next_scanline < info->image_height) {
    jpeg_write_scanlines(info, rows + info->next_scanline,
                         info->image_height - info->next_scanline);
  }
  jpeg_finish_compress(info);
  return true;
}

void cmyk_to_rgb(const cv::Mat& cmyk, cv::Mat& rgb) {
  for (int y = 0; y < cmyk.rows; ++y) {
    const unsigned char* s = cmyk.ptr(y);
    unsigned char* t = rgb.ptr(y);
    for (int x = 0; x < cmyk.cols; ++x, s += 4, t += 3) {
      const int k = s[3];
      t[0] = static_cast<unsigned char>(k - ((255 - s[0]) * k >> 8));
      t[1] = static_cast<unsigned char>(k - ((255 - s[1]) * k >> 8));
      t[2] = static_cast<unsigned char>(k - ((255 - s[2]) * k >> 8));
    }
  }
}

}  // namespace

void decode_jpeg(ByteSpan bytes, cv::Mat& out, const Limits& limits, const std::string& what) {
  JpegErrors errors;
  set_up(errors);
  jpeg_decompress_struct info{};
  info.err = &errors.manager;
  struct Destroy {
    jpeg_decompress_struct* info;
    ~Destroy() { jpeg_destroy_decompress(info); }
  } destroy{&info};
  JpegShape shape;
  const auto fail = [&]() {
    if (errors.premature_end) {
      return Error(what + " is truncated: the JPEG data ends before the image does");
    }
    return Error(what + " is not a valid JPEG: " + errors.message);
  };
  if (!read_jpeg_header(&info, &errors, bytes.data(), bytes.size(), &shape)) {
    throw fail();
  }
  check_pixel_limit(shape.width, shape.height, limits, what);
  const bool gray = shape.components == 1;
  const bool cmyk = shape.space == JCS_CMYK || shape.space == JCS_YCCK;
  cv::Mat cmyk_image;
  cv::Mat& target = cmyk ? cmyk_image : out;
  const int rows = static_cast<int>(shape.height);
  const int cols = static_cast<int>(shape.width);
  prepare_image(target, rows, cols, cmyk ? CV_8UC4 : gray ? CV_8UC1 : CV_8UC3);
  std::vector<unsigned char*> row_pointers(shape.height);
  for (int y = 0; y < rows; ++y) {
    row_pointers[static_cast<std::size_t>(y)] = target.ptr(y);
  }
  std::size_t trailing = 0;
  bool another = false;
  const J_COLOR_SPACE space = cmyk ? JCS_CMYK : gray ? JCS_GRAYSCALE : JCS_RGB;
  if (!read_jpeg_pixels(&info, &errors, space, row_pointers.data(), &trailing, &another)) {
    throw fail();
  }
  if (errors.premature_end) {
    throw fail();
  }
  if (another) {
    throw Error(what + " holds more than one JPEG image (read a JPEG stream as frames)");
  }
  if (cmyk) {
    prepare_image(out, rows, cols, CV_8UC3);
    cmyk_to_rgb(cmyk_image, out);
  }
}

void encode_jpeg(const cv::Mat& image, int quality, std::string& out) {
  check_can_hold(Format::jpeg, image);
  const JpegSettings settings{image.cols, image.rows, image.channels(),
                              image.channels() == 1 ? JCS_GRAYSCALE : JCS_RGB,
                              std::clamp(quality, 1, 100)};
  std::vector<unsigned char*> rows(static_cast<std::size_t>(image.rows));
  for (int y = 0; y < image.rows; ++y) {
    rows[y] = const_cast<unsigned char*>(image.ptr(y));
  }
  JpegErrors errors;
  set_up(errors);
  jpeg_compress_struct info{};
  info.err = &errors.manager;
  unsigned char* buffer = nullptr;
  unsigned long size = 0;
  const bool ok = write_jpeg(&info, &errors, &settings, rows.data(), &buffer, &size);
  jpeg_destroy_compress(&info);
  const std::unique_ptr<unsigned char, decltype(&std::free)> owned(buffer, &std::free);
  if (!ok) {
    throw Error(std::string("encoding a JPEG failed: ") + errors.message);
  }
  out.assign(reinterpret_cast<const char*>(buffer), size);
}

}  // namespace eq::io
