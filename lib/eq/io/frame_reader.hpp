#pragma once
// Reading frame streams (conventions section 6).
//
// A FrameReader reads a file, or standard input for "-", as a stream of frames. Each frame's
// format is found from its magic bytes, so one stream may hold concatenated PNG and netpbm
// (PNM, PAM, PFM) frames in any mix:
//   png     the chunks are walked to IEND to find the frame's end without decoding, then the
//           frame is decoded from memory;
//   netpbm  the header is parsed and exactly the raster's bytes are read (whitespace between
//           netpbm frames is skipped, as netpbm does);
//   jpeg    the markers are walked to EOI (segment lengths, then the entropy-coded data of
//           each scan), then the frame is decoded natively; bytes after the last JPEG frame
//           that start no frame are that file's trailer and are ignored, as decoders do;
//   other   any other format (TIFF, BMP, WebP, ...): the frame is the rest of the input,
//           decoded through the imgcodecs plug-in (imgcodecs_plugin.hpp).
// No frame is read past its end, and the next frame's magic is looked at only when the caller
// asks for the next frame, so in a closed loop frame n is returned before frame n + 1 is sent
// (man eq(7), CLOSED LOOP).
// An empty input is a stream of no frames. A frame cut short is an eq::Error naming the frame
// (1-based) and the source: "frame 3 of 'x.pam' is truncated: expected 150528 bytes of pixels,
// got 1000". Memory is bounded by one frame: the reader holds one encoded frame at a time, and
// reuses the decoded image's memory when the caller has let go of the previous frame's image.
// Not thread-safe; one reader per stream.

#include <memory>
#include <optional>
#include <string>

#include "eq/io/bytes.hpp"
#include "eq/io/frame.hpp"

namespace eq::io {

Frame read_image_file(const std::string& path, const Limits& limits);

// A frame whose decoding may happen on another thread than its reading (FrameReader::
// next_undecoded): a PNG frame holds its encoded bytes until decode() is called; any other
// frame comes decoded. This is how -j N decodes PNG streams on the workers while one thread
// reads the stream, which decoding would otherwise hold up (half of a PNG frame's work).
struct UndecodedFrame {
  Frame frame;       // frame.image is empty while `png` holds bytes
  ByteBuffer png;    // a PNG frame's encoded bytes, until decode()
  std::string what;  // "frame 3 of 'x.png'", for messages
  Limits limits;

  // Decodes the PNG bytes into frame.image and releases them; does nothing for a frame that
  // came decoded. Throws eq::Error naming the frame, as FrameReader::next() would have.
  void decode();
};

class FrameReader {
 public:
  // Opens `path` ("-" = standard input); throws eq::Error when it cannot be opened.
  explicit FrameReader(const std::string& path, const Limits& limits = {});
  ~FrameReader();
  FrameReader(const FrameReader&) = delete;
  FrameReader& operator=(const FrameReader&) = delete;

  // The next frame, or nothing at a clean end of the stream. Throws eq::Error for a partial,
  // corrupt or too large frame, or when reading fails.
  std::optional<Frame> next();
  // The same frame as next() would give, but a PNG frame undecoded (see UndecodedFrame).
  std::optional<UndecodedFrame> next_undecoded();
  // True when nothing but whitespace after a netpbm frame is left (reads ahead if needed).
  bool at_end();
  // How many frames next() has returned.
  int frames_read() const { return m_frames; }
  // ByteInput::allow_interrupt and interrupt, for the thread that stops a run while another
  // waits in next().
  void allow_interrupt() { m_input->allow_interrupt(); }
  void interrupt() { m_input->interrupt(); }
  // "'path'" or "standard input", for messages.
  const std::string& name() const { return m_input->name(); }

 private:
  friend Frame read_image_file(const std::string& path, const Limits& limits);

  // "frame 3 of 'x.pam'"
  std::string frame_name(int number) const;
  // The format of the next frame, or nothing at a clean end of the stream (reads ahead).
  std::optional<Format> peek_format();
  void skip_netpbm_whitespace();
  void read_png_frame(const std::string& what);
  void read_jpeg_frame(const std::string& what);
  // Appends exactly `count` input bytes to m_bytes; throws eq::Error "<what> is truncated: the
  // JPEG data ends <inside>" when the input ends first, or when the frame passes the limit.
  void append_input(std::size_t count, const std::string& what, const char* inside);

  std::unique_ptr<ByteInput> m_input;
  Limits m_limits;
  int m_frames = 0;
  bool m_after_netpbm = false;
  bool m_after_jpeg = false;
  bool m_whole_input_read = false;
  ByteBuffer m_bytes;  // the encoded frame, for formats decoded from memory
  cv::Mat m_image;     // the last decoded image, reused when nobody else holds it
};

// Decodes one image of any format that fills `bytes`. Throws eq::Error naming `what`.
Frame decode_image(ByteSpan bytes, const Limits& limits = {},
                   const std::string& what = "the image");

// Reads the one image in the file at `path` ("-" = standard input). Throws eq::Error when the
// file is empty or holds more than one frame (a stream, to be read with FrameReader).
Frame read_image_file(const std::string& path, const Limits& limits = {});

}  // namespace eq::io
