// Frame streams: concatenated PNG, netpbm and mixed frames read back frame by frame, streams cut
// at every byte, pipes, standard input, limits, single-image files and the writers.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <thread>

#include "eq/error.hpp"
#include "eq/io/frame_reader.hpp"
#include "eq/io/frame_writer.hpp"
#include "test_support.hpp"

#include "io_support.hpp"

namespace eq::io {
namespace {

using eq::test::error_of;

using iotest::max_difference;
using iotest::random_image;

std::string stream_imencode(const char* extension, const cv::Mat& bgr) {
  std::vector<unsigned char> bytes;
  EXPECT_TRUE(cv::imencode(extension, bgr, bytes));
  return {bytes.begin(), bytes.end()};
}

std::vector<Frame> read_all_frames(const std::string& path, const Limits& limits = {}) {
  FrameReader reader(path, limits);
  std::vector<Frame> frames;
  while (auto frame = reader.next()) {
    frame->image = frame->image.clone();
    frames.push_back(std::move(*frame));
  }
  EXPECT_EQ(reader.frames_read(), static_cast<int>(frames.size()));
  EXPECT_FALSE(reader.next());  // the end stays the end
  return frames;
}

struct StreamWritten {
  cv::Mat image;
  Format format;
};

// Writes `frames` with a FrameWriter into a file and returns the file's path.
std::string write_stream(const std::vector<StreamWritten>& frames, const std::string& name) {
  const std::string path = iotest::temp_dir() + "/" + name;
  std::FILE* file = std::fopen(path.c_str(), "wb");
  EXPECT_NE(file, nullptr);
  FrameWriter writer(file, quote(path));
  for (const auto& f : frames) {
    writer.write(f.image, {f.format});
  }
  EXPECT_EQ(writer.frames_written(), static_cast<int>(frames.size()));
  EXPECT_EQ(std::fclose(file), 0);
  return path;
}

TEST(IoStream, ConcatenatedPngFramesComeBackOneByOne) {
  std::vector<StreamWritten> frames;
  for (int i = 0; i < 5; ++i) {
    const int type = i % 2 == 0 ? CV_8UC3 : CV_16UC(1 + i % 4);
    frames.push_back({random_image(3 + i, 5 + 2 * i, type, i), Format::png});
  }
  const std::string path = write_stream(frames, "frames.png");
  const auto back = read_all_frames(path);
  ASSERT_EQ(back.size(), frames.size());
  for (std::size_t i = 0; i < back.size(); ++i) {
    EXPECT_EQ(back[i].format, Format::png);
    EXPECT_EQ(max_difference(back[i].image, frames[i].image), 0) << "frame " << i + 1;
  }
  // imgcodecs, reading the file as one image, sees the first frame.
  EXPECT_EQ(
      max_difference(iotest::bgr_to_rgb(cv::imread(path, cv::IMREAD_UNCHANGED)), frames[0].image),
      0);
}

TEST(IoStream, ConcatenatedPamAndMixedFramesComeBackOneByOne) {
  const std::vector<StreamWritten> frames = {
      {random_image(224, 224, CV_8UC3, 1), Format::pam},
      {random_image(1, 1, CV_8UC4, 2), Format::pam},
      {random_image(5, 3, CV_16UC2, 3), Format::pam},
      {random_image(4, 6, CV_32FC3, 4), Format::pfm},
      {random_image(7, 2, CV_16UC1, 5), Format::pnm},
      {random_image(6, 6, CV_8UC4, 6), Format::png},
      {random_image(3, 5, CV_8UC3, 7), Format::pnm},
  };
  const auto back = read_all_frames(write_stream(frames, "mixed"));
  ASSERT_EQ(back.size(), frames.size());
  for (std::size_t i = 0; i < back.size(); ++i) {
    EXPECT_EQ(back[i].format, frames[i].format) << i;
    EXPECT_EQ(max_difference(back[i].image, frames[i].image), 0) << "frame " << i + 1;
  }
  EXPECT_EQ(back[1].tuple_type, "RGB_ALPHA");
  EXPECT_EQ(back[2].tuple_type, "GRAYSCALE_ALPHA");
}

TEST(IoStream, StreamsWrittenByOthersAreRead) {
  // PNGs from imgcodecs, and plain netpbm frames separated by newlines as netpbm writes them.
  const cv::Mat a = random_image(4, 5, CV_8UC3, 1);
  const cv::Mat b = random_image(6, 2, CV_16UC1, 2);
  const std::string path = iotest::temp_dir() + "/others";
  iotest::write_file(path, stream_imencode(".png", a) + stream_imencode(".png", b) +
                               "P2 2 1 255\n3 4\n\n" + "P3\n1 1\n255\n1 2 3\n");
  const auto back = read_all_frames(path);
  ASSERT_EQ(back.size(), 4u);
  EXPECT_EQ(max_difference(back[0].image, iotest::bgr_to_rgb(a)), 0);
  EXPECT_EQ(max_difference(back[1].image, b), 0);
  EXPECT_EQ(back[2].image.at<unsigned char>(0, 1), 4);
  EXPECT_EQ(back[3].image.at<cv::Vec3b>(0, 0), cv::Vec3b(1, 2, 3));
}

TEST(IoStream, AWriterWritesJpegFramesAmongOthers) {
  // JPEG frames are self-delimiting (the reader cuts at each end-of-image marker), so a
  // writer takes any frame after one; io_closed_loop_test reads such streams.
  cv::Mat photo(16, 16, CV_8UC3, cv::Scalar(30, 120, 200));
  const std::string path = iotest::temp_dir() + "/jpeg-then-png";
  std::FILE* file = std::fopen(path.c_str(), "wb");
  ASSERT_TRUE(file);
  FrameWriter writer(file);
  writer.write(photo, {Format::jpeg});
  writer.write(photo, {Format::png});
  writer.write(photo, {Format::jpeg});
  EXPECT_EQ(writer.frames_written(), 3);
  std::fclose(file);
  const auto back = read_all_frames(path);
  ASSERT_EQ(back.size(), 3u);
  EXPECT_EQ(back[0].format, Format::jpeg);
  EXPECT_EQ(max_difference(back[1].image, photo), 0);
  EXPECT_LE(max_difference(back[2].image, photo), 3);
}

TEST(IoStream, AnEmptyInputHasNoFrames) {
  const std::string path = iotest::temp_dir() + "/empty";
  iotest::write_file(path, "");
  FrameReader reader(path);
  EXPECT_FALSE(reader.next());
  EXPECT_EQ(reader.frames_read(), 0);
  EXPECT_EQ(reader.name(), quote(path));
}

// Cuts a three-frame stream after every byte: a cut at a frame boundary gives the whole frames
// before it and a clean end; any other cut gives those frames and then an error naming the
// frame that was cut and the file.
TEST(IoStream, EveryCutIsACleanEndOrAnErrorNamingTheFrame) {
  const std::vector<std::string> frames = {
      encode(random_image(3, 2, CV_8UC3, 1), {Format::png}),
      encode(random_image(2, 3, CV_16UC4, 2), {Format::pam}),
      encode(random_image(2, 2, CV_32FC1, 3), {Format::pfm}),
      encode(random_image(1, 2, CV_8UC2, 4), {Format::png}),
  };
  std::string stream;
  std::vector<std::size_t> ends;
  for (const auto& f : frames) {
    stream += f;
    ends.push_back(stream.size());
  }
  const std::string path = iotest::temp_dir() + "/cut";
  for (std::size_t length = 0; length <= stream.size(); ++length) {
    iotest::write_file(path, stream.substr(0, length));
    const std::size_t whole =
        static_cast<std::size_t>(std::upper_bound(ends.begin(), ends.end(), length) - ends.begin());
    FrameReader reader(path);
    std::size_t got = 0;
    std::string message = "(no error)";
    try {
      while (reader.next()) {
        ++got;
      }
    } catch (const Error& e) {
      message = e.what();
    }
    EXPECT_EQ(got, whole) << "cut at " << length;
    const bool boundary = length == 0 || std::find(ends.begin(), ends.end(), length) != ends.end();
    if (boundary) {
      EXPECT_EQ(message, "(no error)") << "cut at " << length;
    } else {
      const std::string expected = "frame " + std::to_string(whole + 1) + " of " + quote(path);
      EXPECT_EQ(message.rfind(expected, 0), 0u) << "cut at " << length << ": " << message;
    }
  }
}

TEST(IoStream, TruncationMessagesSayWhatIsMissing) {
  const cv::Mat image = random_image(224, 224, CV_8UC3, 1);
  const std::string pam = encode(image, {Format::pam});
  const std::string path = iotest::temp_dir() + "/x.pam";
  const std::size_t header = pam.size() - 150528;
  iotest::write_file(path, pam + pam + pam.substr(0, header + 1000));
  FrameReader reader(path);
  reader.next();
  reader.next();
  EXPECT_EQ(
      error_of([&] { reader.next(); }),
      "frame 3 of " + quote(path) + " is truncated: expected 150528 bytes of pixels, got 1000");
}

TEST(IoStream, LimitsRefuseAFrameBeforeReadingIt) {
  const std::string path = iotest::temp_dir() + "/limits";
  iotest::write_file(
      path, encode(random_image(2, 2, CV_8UC1), {Format::png}) + "P6\n100000 100000\n255\n");
  FrameReader reader(path);
  EXPECT_TRUE(reader.next());
  EXPECT_EQ(error_of([&] { reader.next(); }),
            "frame 2 of " + quote(path) +
                " announces 100000x100000 pixels (10000000000), more than the limit of 268435456 "
                "pixels");
  const std::string png = iotest::temp_dir() + "/big.png";
  iotest::write_file(png, encode(random_image(64, 64, CV_8UC3), {Format::png}));
  EXPECT_NE(error_of([&] {
              read_all_frames(png, {1u << 20, 100});
            }).find("is longer than the limit of 100 bytes"),
            std::string::npos);
  EXPECT_NE(error_of([&] { read_all_frames(png, {4095}); }).find("announces 64x64 pixels (4096)"),
            std::string::npos);
}

TEST(IoStream, ReusesImageMemoryOnlyWhenTheCallerLetGo) {
  const cv::Mat a = random_image(8, 8, CV_8UC3, 1);
  const cv::Mat b = random_image(8, 8, CV_8UC3, 2);
  const std::string path = iotest::temp_dir() + "/reuse";
  iotest::write_file(
      path, encode(a, {Format::pam}) + encode(b, {Format::pam}) + encode(a, {Format::png}));
  FrameReader reader(path);
  const cv::Mat kept = reader.next()->image;
  const cv::Mat second = reader.next()->image;
  EXPECT_NE(kept.data, second.data);
  EXPECT_EQ(max_difference(kept, a), 0);  // not overwritten by frame 2
  EXPECT_EQ(max_difference(second, b), 0);
}

TEST(IoStream, ReadsStandardInput) {
  const std::string path = iotest::temp_dir() + "/stdin.pam";
  const cv::Mat image = random_image(3, 4, CV_8UC3, 1);
  iotest::write_file(path, encode(image, {Format::pam}) + encode(image, {Format::png}));
  const int saved = ::dup(STDIN_FILENO);
  const int fd = ::open(path.c_str(), O_RDONLY);
  ASSERT_GE(fd, 0);
  ::dup2(fd, STDIN_FILENO);
  ::close(fd);
  std::vector<Frame> frames;
  std::string name;
  {
    FrameReader reader("-");
    name = reader.name();
    while (auto frame = reader.next()) {
      frames.push_back(*frame);
    }
  }
  ::dup2(saved, STDIN_FILENO);
  ::close(saved);
  EXPECT_EQ(name, "standard input");
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(max_difference(frames[1].image, image), 0);
}

// A producer that sends one frame and waits for the answer before sending the next (a policy
// loop) must get the answer: the reader may not wait for bytes beyond the frame.
TEST(IoStream, APipeFrameIsReturnedWithoutWaitingForTheNext) {
  for (Format format : {Format::png, Format::pam, Format::pfm}) {
    const cv::Mat image = random_image(5, 7, format == Format::pfm ? CV_32FC3 : CV_8UC3, 1);
    const std::string frame = encode(image, {format});
    int fds[2];
    ASSERT_EQ(::pipe(fds), 0);
    std::mutex mutex;
    std::condition_variable answered;
    bool got_first = false;
    std::atomic<bool> timed_out = false;
    std::thread producer([&] {
      (void)!::write(fds[1], frame.data(), frame.size());
      std::unique_lock lock(mutex);
      if (!answered.wait_for(lock, std::chrono::seconds(10), [&] { return got_first; })) {
        timed_out = true;
      }
      lock.unlock();
      (void)!::write(fds[1], frame.data(), frame.size());
      ::close(fds[1]);
    });
    const std::string path = "/dev/fd/" + std::to_string(fds[0]);
    {
      FrameReader reader(path);
      ASSERT_TRUE(reader.next());
      {
        std::lock_guard lock(mutex);
        got_first = true;
      }
      answered.notify_one();
      EXPECT_TRUE(reader.next());
      EXPECT_FALSE(reader.next());
    }
    producer.join();
    ::close(fds[0]);
    EXPECT_FALSE(timed_out) << to_string(format) << ": the reader waited for the next frame";
  }
}

TEST(IoStream, ReadImageFileReadsExactlyOneImage) {
  const std::string dir = iotest::temp_dir();
  const cv::Mat image = random_image(9, 4, CV_16UC3, 1);
  const std::string png = encode(image, {Format::png});
  iotest::write_file(dir + "/one.png", png);
  const Frame frame = read_image_file(dir + "/one.png");
  EXPECT_EQ(frame.format, Format::png);
  EXPECT_EQ(max_difference(frame.image, image), 0);

  iotest::write_file(dir + "/two.png", png + png);
  EXPECT_EQ(error_of([&] { read_image_file(dir + "/two.png"); }),
            quote(dir + "/two.png") +
                " holds more than one image (a stream of frames); read it as a frame stream");
  iotest::write_file(dir + "/tail.png", png + "junk");
  EXPECT_NE(error_of([&] {
              read_image_file(dir + "/tail.png");
            }).find("has unexpected bytes after its image (starting with bytes 6a 75 6e 6b)"),
            std::string::npos);
  iotest::write_file(dir + "/empty.png", "");
  EXPECT_EQ(error_of([&] { read_image_file(dir + "/empty.png"); }),
            quote(dir + "/empty.png") + " is empty: it holds no image");
  EXPECT_EQ(error_of([&] { read_image_file(dir + "/missing.png"); }),
            "cannot open " + quote(dir + "/missing.png") + ": No such file or directory");
}

TEST(IoStream, WriteImageFileWritesWhatImreadReads) {
  const std::string dir = iotest::temp_dir();
  const cv::Mat image = random_image(11, 6, CV_8UC4, 1);
  write_image_file(dir + "/out.png", image, {Format::png});
  EXPECT_EQ(
      max_difference(iotest::bgr_to_rgb(cv::imread(dir + "/out.png", cv::IMREAD_UNCHANGED)), image),
      0);
  const cv::Mat gray = random_image(11, 6, CV_16UC1, 2);
  write_image_file(dir + "/out.pgm", gray, {Format::pnm});
  EXPECT_EQ(max_difference(cv::imread(dir + "/out.pgm", cv::IMREAD_UNCHANGED), gray), 0);
  EXPECT_THROW(write_image_file(dir + "/bad.jpg", gray, {Format::jpeg}), Error);
  EXPECT_FALSE(std::filesystem::exists(dir + "/bad.jpg"));
}

TEST(IoStream, WriteFailuresAreErrors) {
  std::FILE* full = std::fopen("/dev/full", "wb");
  ASSERT_NE(full, nullptr);
  FrameWriter writer(full, "'/dev/full'");
  EXPECT_EQ(error_of([&] { writer.write(random_image(64, 64, CV_8UC3), {Format::pam}); }),
            "writing frame 1 to '/dev/full' failed: No space left on device");
  EXPECT_EQ(writer.frames_written(), 0);
  std::fclose(full);
}

}  // namespace
}  // namespace eq::io
