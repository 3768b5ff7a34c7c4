// FrameReader::next_undecoded: the frames next() gives, with a PNG frame's decoding left to
// UndecodedFrame::decode() (on any thread), and the same message for a damaged frame.
#include <gtest/gtest.h>

#include <string>
#include <thread>
#include <vector>

#include "eq/error.hpp"
#include "eq/io/frame_reader.hpp"
#include "eq/io/frame_writer.hpp"
#include "test_support.hpp"

#include "io_support.hpp"

namespace eq::io {
namespace {

using iotest::max_difference;
using iotest::random_image;

struct UndecodedWritten {
  cv::Mat image;
  Format format;
};

std::string stream_file(const std::vector<UndecodedWritten>& frames, const std::string& name) {
  std::string bytes;
  for (const auto& f : frames) {
    bytes += encode(f.image, {f.format});
  }
  const std::string path = iotest::temp_dir() + "/" + name;
  iotest::write_file(path, bytes);
  return path;
}

TEST(IoUndecoded, GivesTheFramesOfNextWithPngDecodedLater) {
  const std::vector<UndecodedWritten> frames = {
      {random_image(5, 7, CV_8UC3, 1), Format::png},
      {random_image(3, 3, CV_16UC2, 2), Format::pam},
      {random_image(9, 4, CV_16UC1, 3), Format::png},
      {random_image(2, 6, CV_32FC1, 4), Format::pfm},
      {random_image(1, 1, CV_8UC4, 5), Format::png},
  };
  const std::string path = stream_file(frames, "undecoded-mixed");
  FrameReader reader(path);
  std::vector<UndecodedFrame> read;
  while (auto frame = reader.next_undecoded()) {
    read.push_back(std::move(*frame));
  }
  ASSERT_EQ(read.size(), frames.size());
  EXPECT_EQ(reader.frames_read(), static_cast<int>(frames.size()));
  // Decoded on other threads, in reverse order, after the whole stream was read.
  std::vector<std::thread> threads;
  for (std::size_t i = read.size(); i-- > 0;) {
    const bool png = frames[i].format == Format::png;
    EXPECT_EQ(read[i].frame.image.empty(), png) << "frame " << i + 1;
    EXPECT_EQ(read[i].what, "frame " + std::to_string(i + 1) + " of " + quote(path));
    threads.emplace_back([&read, i] { read[i].decode(); });
  }
  for (auto& t : threads) {
    t.join();
  }
  for (std::size_t i = 0; i < read.size(); ++i) {
    EXPECT_EQ(read[i].frame.format, frames[i].format) << "frame " << i + 1;
    EXPECT_EQ(max_difference(read[i].frame.image, frames[i].image), 0) << "frame " << i + 1;
    EXPECT_EQ(read[i].png.size(), 0u) << "frame " << i + 1;
  }
  EXPECT_EQ(read[1].frame.tuple_type, "GRAYSCALE_ALPHA");
}

TEST(IoUndecoded, ADamagedPngFrameFailsInDecodeWithNextsMessage) {
  std::string good = encode(random_image(6, 6, CV_8UC3, 7), {Format::png});
  std::string bad = encode(random_image(8, 5, CV_8UC1, 8), {Format::png});
  const std::size_t idat = bad.find("IDAT");
  ASSERT_NE(idat, std::string::npos);
  bad[idat + 6] = static_cast<char>(bad[idat + 6] ^ 0x41);  // in the data; the CRC now fails
  const std::string path = iotest::temp_dir() + "/undecoded-damaged";
  iotest::write_file(path, good + bad);

  FrameReader plain(path);
  ASSERT_TRUE(plain.next());
  const std::string expected = test::error_of([&] { plain.next(); });
  ASSERT_EQ(expected.rfind("frame 2 of " + quote(path) + " is not a valid PNG", 0), 0u) << expected;

  FrameReader reader(path);
  auto first = reader.next_undecoded();
  auto second = reader.next_undecoded();  // the chunks are whole: reading succeeds
  ASSERT_TRUE(first && second);
  EXPECT_FALSE(reader.next_undecoded());
  first->decode();
  EXPECT_EQ(test::error_of([&] { second->decode(); }), expected);
}

}  // namespace
}  // namespace eq::io
