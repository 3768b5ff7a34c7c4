// Closed loops (man eq(7), CLOSED LOOP): a reader returns frame n (or line n) while the writer
// has sent nothing after it and keeps the pipe open, for every self-delimiting format, and it
// cuts JPEG streams at each end-of-image marker.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <sys/stat.h>

#include <chrono>
#include <filesystem>
#include <future>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <thread>

#include "eq/action/document_reader.hpp"
#include "eq/error.hpp"
#include "eq/io/frame_reader.hpp"
#include "eq/io/frame_writer.hpp"
#include "eq/io/line_reader.hpp"
#include "eq/io/record_output.hpp"
#include "eq/jsonl.hpp"
#include "test_support.hpp"

#include "io_support.hpp"

namespace eq::io {
namespace {

using iotest::max_difference;
using iotest::random_image;

// A pipe whose write end stays open until the test says so; readers open "/dev/fd/N".
class OpenPipe {
 public:
  OpenPipe() {
    int fds[2];
    EXPECT_EQ(::pipe(fds), 0);
    m_read = fds[0];
    m_write = fds[1];
  }
  ~OpenPipe() {
    close_writer();
    ::close(m_read);
  }
  std::string path() const { return "/dev/fd/" + std::to_string(m_read); }
  void send(const std::string& bytes) {
    std::size_t done = 0;
    while (done < bytes.size()) {
      const ssize_t n = ::write(m_write, bytes.data() + done, bytes.size() - done);
      ASSERT_GT(n, 0);
      done += static_cast<std::size_t>(n);
    }
  }
  void close_writer() {
    if (m_write >= 0)
      ::close(m_write);
    m_write = -1;
  }

 private:
  int m_read = -1;
  int m_write = -1;
};

// Runs `read` on another thread; true when it returned within the time. If it did not, the
// pipe is closed so that the read ends and the test can fail instead of hanging.
template <class F>
bool returns_in_time(OpenPipe& pipe, F&& read) {
  auto done = std::async(std::launch::async, std::forward<F>(read));
  if (done.wait_for(std::chrono::seconds(5)) == std::future_status::ready) {
    done.get();
    return true;
  }
  pipe.close_writer();
  try {
    done.get();
  } catch (const std::exception&) {
  }
  return false;
}

std::string encoded(const cv::Mat& image, Format format) {
  return encode(image, {format});
}

TEST(IoClosedLoop, EachFrameIsReturnedBeforeTheNextIsSent) {
  struct Case {
    Format format;
    int type;
  };
  // Frames of 1x1 too: the smallest netpbm frame is shorter than a PNG signature.
  for (const Case c :
       {Case{Format::png, CV_8UC3}, Case{Format::png, CV_16UC1}, Case{Format::pnm, CV_8UC1},
        Case{Format::pnm, CV_8UC3}, Case{Format::pam, CV_8UC4}, Case{Format::pfm, CV_32FC3},
        Case{Format::jpeg, CV_8UC3}, Case{Format::jpeg, CV_8UC1}}) {
    for (const cv::Size size : {cv::Size(1, 1), cv::Size(5, 3), cv::Size(64, 48)}) {
      const std::string label = to_string(c.format) + " " + std::to_string(size.width) + "x" +
                                std::to_string(size.height);
      OpenPipe pipe;
      FrameReader reader(pipe.path());
      for (int n = 1; n <= 3; ++n) {
        const cv::Mat image = random_image(size.height, size.width, c.type, n);
        const std::string bytes = encoded(image, c.format);
        pipe.send(bytes);
        std::optional<Frame> frame;
        ASSERT_TRUE(returns_in_time(pipe, [&] { frame = reader.next(); }))
            << label << ": frame " << n << " waited for the next one";
        ASSERT_TRUE(frame) << label;
        EXPECT_EQ(frame->format, c.format) << label;
        if (c.format == Format::jpeg) {  // lossy: imgcodecs decodes the same bytes
          EXPECT_LE(max_difference(frame->image, iotest::bgr_to_rgb(iotest::imdecode(bytes))), 2)
              << label;
        } else {
          EXPECT_EQ(max_difference(frame->image, image), 0) << label;
        }
      }
      pipe.close_writer();
      EXPECT_FALSE(reader.next()) << label;
    }
  }
}

TEST(IoClosedLoop, JpegFramesFormAStreamWithOtherFormats) {
  const cv::Mat gray = random_image(4, 4, CV_8UC1, 1);
  cv::Mat photo(16, 16, CV_8UC3, cv::Scalar(30, 120, 200));
  const std::string path = iotest::temp_dir() + "/png-jpeg-jpeg-pam";
  // A trailer after the last JPEG (an appended preview, padding) is ignored, as decoders do.
  iotest::write_file(path, encoded(gray, Format::png) + encoded(photo, Format::jpeg) +
                               encoded(photo, Format::jpeg) + encoded(gray, Format::pam) +
                               encoded(photo, Format::jpeg) + std::string(7, '\0') + "trailer");
  FrameReader reader(path);
  std::vector<Format> formats;
  while (auto frame = reader.next()) {
    formats.push_back(frame->format);
    if (frame->format == Format::jpeg) {
      EXPECT_LE(max_difference(frame->image, photo), 3);
    }
  }
  EXPECT_EQ(formats, (std::vector<Format>{Format::png, Format::jpeg, Format::jpeg, Format::pam,
                                          Format::jpeg}));
  // The photos of skimage: real encoders' markers (EXIF, progressive scans) and imgcodecs as
  // the oracle for each frame of a stream of all of them.
  if (!test::have_skimage())
    return;
  std::string stream;
  std::vector<cv::Mat> expected;
  for (const char* name : {"hubble_deep_field.jpg", "rocket.jpg", "retina.jpg"}) {
    const std::string bytes = iotest::read_file(test::skimage_data_dir() + "/" + name);
    stream += bytes;
    expected.push_back(iotest::bgr_to_rgb(iotest::imdecode(bytes)));
  }
  iotest::write_file(path, stream);
  FrameReader photos(path);
  for (const cv::Mat& want : expected) {
    auto frame = photos.next();
    ASSERT_TRUE(frame);
    EXPECT_LE(max_difference(frame->image, want), 2);
  }
  EXPECT_FALSE(photos.next());
}

TEST(IoClosedLoop, ACutJpegFrameNamesTheFrame) {
  const cv::Mat photo = random_image(32, 32, CV_8UC3, 3);
  const std::string one = encoded(photo, Format::jpeg);
  const std::string path = iotest::temp_dir() + "/cut-jpeg";
  // From 3 bytes on (ff d8 ff): fewer cannot be told from a trailer, which is ignored.
  for (std::size_t length :
       {std::size_t(3), std::size_t(4), std::size_t(30), one.size() / 2, one.size() - 1}) {
    iotest::write_file(path, one + one.substr(0, length));
    FrameReader reader(path);
    ASSERT_TRUE(reader.next());
    const std::string message = test::error_of([&] { reader.next(); });
    EXPECT_NE(message.find("frame 2 of '" + path + "' is truncated"), std::string::npos)
        << length << ": " << message;
  }
}

TEST(IoClosedLoop, EachLineIsReturnedBeforeTheNextIsSent) {
  OpenPipe pipe;
  LineReader lines(pipe.path());
  std::string line;
  EXPECT_FALSE(lines.ready());
  pipe.send("{\"a\": 1}\n{\"b\"");
  EXPECT_TRUE(lines.ready());
  ASSERT_TRUE(returns_in_time(pipe, [&] { lines.next(line, 100); }));
  EXPECT_EQ(line, "{\"a\": 1}");
  EXPECT_FALSE(lines.ready()) << "half a line is not a line";
  pipe.send(": 2}\n");
  EXPECT_TRUE(lines.ready());
  ASSERT_TRUE(returns_in_time(pipe, [&] { lines.next(line, 100); }));
  EXPECT_EQ(line, "{\"b\": 2}");
  EXPECT_EQ(lines.line_number(), 2);
  pipe.close_writer();
  EXPECT_TRUE(lines.ready()) << "the end is ready too";
  EXPECT_FALSE(lines.next(line, 100));
}

TEST(IoClosedLoop, HasLineSaysWhetherAWholeLineIsWaiting) {
  OpenPipe pipe;
  LineReader lines(pipe.path());
  std::string line;
  EXPECT_FALSE(lines.has_line());
  pipe.send("  \t\r\n\n{\"a\"");
  EXPECT_FALSE(lines.has_line()) << "blank lines and half a line are not a line";
  pipe.send(": 1}\n{\"b\": 2}\n");
  EXPECT_TRUE(lines.has_line());
  ASSERT_TRUE(lines.next(line, 100));  // the first blank line
  ASSERT_TRUE(lines.next(line, 100));
  ASSERT_TRUE(lines.next(line, 100));
  EXPECT_EQ(line, "{\"a\": 1}");
  EXPECT_TRUE(lines.has_line()) << "the second line is buffered";
  ASSERT_TRUE(lines.next(line, 100));
  EXPECT_FALSE(lines.has_line());
  pipe.send("{\"c\": 3}");
  pipe.close_writer();
  EXPECT_TRUE(lines.has_line()) << "a last line without its newline is a line";
  ASSERT_TRUE(lines.next(line, 100));
  EXPECT_FALSE(lines.has_line()) << "the end is not a line";
  EXPECT_TRUE(lines.ready()) << "but next() would not wait";
}

TEST(IoClosedLoop, JsonReadersReturnEachDocumentAsItArrives) {
  {
    OpenPipe pipe;
    JsonLinesReader reader(pipe.path());
    for (int n = 1; n <= 3; ++n) {
      pipe.send("{\"n\": " + std::to_string(n) + "}\n");
      std::optional<nlohmann::json> doc;
      ASSERT_TRUE(returns_in_time(pipe, [&] { doc = reader.next(); })) << n;
      EXPECT_EQ((*doc)["n"], n);
    }
  }
  {
    OpenPipe pipe;
    action::DocumentReader reader(pipe.path(), "the actions");
    for (int n = 1; n <= 3; ++n) {
      pipe.send("{\"n\": " + std::to_string(n) + "}\n");
      std::optional<action::Json> doc;
      ASSERT_TRUE(returns_in_time(pipe, [&] { doc = reader.next(); })) << n;
      EXPECT_EQ((*doc)["n"], n);
    }
  }
}

TEST(IoClosedLoop, ALongLineIsRefusedBeforeItIsHeld) {
  const std::string path = iotest::temp_dir() + "/long-line";
  iotest::write_file(path, "short\n" + std::string(5000, 'x') + "\nafter\n");
  LineReader lines(path);
  std::string line;
  ASSERT_TRUE(lines.next(line, 100));
  EXPECT_EQ(test::error_of([&] { lines.next(line, 100); }),
            "'" + path + "' line 2 is longer than the limit of 100 bytes of JSON");
  EXPECT_LE(line.size(), 100u);
}

TEST(IoClosedLoop, RecordsGoToAStreamAtOnceAndToAFileAtTheEnd) {
  // A pipe (as /dev/fd/N of bash's process substitution): each record readable at once.
  {
    int fds[2];
    ASSERT_EQ(::pipe(fds), 0);
    {
      RecordOutput out("/dev/fd/" + std::to_string(fds[1]), "the records");
      EXPECT_TRUE(out.streaming());
      LineReader lines("/dev/fd/" + std::to_string(fds[0]));
      std::string line;
      for (int n = 1; n <= 3; ++n) {
        out.write("{\"n\":" + std::to_string(n) + "}\n");
        ASSERT_TRUE(lines.ready()) << n;
        ASSERT_TRUE(lines.next(line, 100));
        EXPECT_EQ(line, "{\"n\":" + std::to_string(n) + "}");
      }
      out.commit();
    }
    ::close(fds[0]);
    ::close(fds[1]);
  }
  // A regular file: nothing until commit, then all of it.
  const std::string path = iotest::temp_dir() + "/records.jsonl";
  {
    RecordOutput out(path, "the records");
    EXPECT_FALSE(out.streaming());
    out.write("{\"n\":1}\n");
    EXPECT_FALSE(std::filesystem::exists(path));
    out.commit();
  }
  EXPECT_EQ(iotest::read_file(path), "{\"n\":1}\n");
  {
    RecordOutput failed(path, "the records");
    failed.write("{\"n\":2}\n");
  }  // not committed: the old file stays
  EXPECT_EQ(iotest::read_file(path), "{\"n\":1}\n");
  // A FIFO whose reader comes later: the writer waits for it, and a run that ends before the
  // reader has read loses nothing.
  const std::string fifo = iotest::temp_dir() + "/records.fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::thread writer([&] {
    RecordOutput out(fifo, "the records");
    EXPECT_TRUE(out.streaming());
    out.write("{\"n\":3}\n");
    out.commit();
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  LineReader lines(fifo, false);
  writer.join();
  std::string line;
  ASSERT_TRUE(lines.next(line, 100));
  EXPECT_EQ(line, "{\"n\":3}");
  EXPECT_FALSE(lines.next(line, 100));
}

}  // namespace
}  // namespace eq::io
