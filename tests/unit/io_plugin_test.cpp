// Formats reached through the imgcodecs plug-in: TIFF and BMP against cv::imread, header probes,
// limits, and the messages when the plug-in is missing or the bytes are no image at all.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <functional>
#include <opencv2/imgcodecs.hpp>

#include "eq/error.hpp"
#include "eq/io/codec.hpp"
#include "eq/io/frame_reader.hpp"
#include "eq/io/frame_writer.hpp"
#include "eq/io/imgcodecs_plugin.hpp"
#include "test_support.hpp"

#include "io_support.hpp"

namespace eq::io {
namespace {

using eq::test::error_of;

using iotest::bgr_to_rgb;
using iotest::max_difference;

ByteSpan plugin_span(const std::string& bytes) {
  return {reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size()};
}

std::string plugin_imencode(const char* extension, const cv::Mat& bgr,
                            const std::vector<int>& params = {}) {
  std::vector<unsigned char> bytes;
  if (!cv::imencode(extension, bgr, bytes, params)) {
    return "";
  }
  return {bytes.begin(), bytes.end()};
}

#define REQUIRE_CODEC_PLUGIN()                                                                    \
  do {                                                                                            \
    if (!imgcodecs_plugin().loaded()) {                                                           \
      GTEST_SKIP() << imgcodecs_plugin().problem << " (build the eq_imgcodecs target: make all)"; \
    }                                                                                             \
  } while (false)

TEST(IoPlugin, SearchPathStartsWithTheEnvironmentThenTheProgramsFolder) {
  const char* saved = std::getenv("EQ_PLUGIN_DIR");
  const std::string old = saved ? saved : "";
  ::setenv("EQ_PLUGIN_DIR", "/a:/b", 1);
  const auto path = plugin_search_path();
  if (saved) {
    ::setenv("EQ_PLUGIN_DIR", old.c_str(), 1);
  } else {
    ::unsetenv("EQ_PLUGIN_DIR");
  }
  ASSERT_GE(path.size(), 4u);
  EXPECT_EQ(path[0], "/a");
  EXPECT_EQ(path[1], "/b");
  const auto exe = std::filesystem::read_symlink("/proc/self/exe");
  EXPECT_EQ(path[2], (exe.parent_path() / "plugins").string());
  EXPECT_EQ(path[3], (exe.parent_path().parent_path() / "lib" / "eq-tools").string());
}

TEST(IoPlugin, WithoutThePluginOtherFormatsAreAClearError) {
  const ImgcodecsPlugin none = load_imgcodecs_plugin({"/nonexistent/a", "/nonexistent/b"});
  EXPECT_FALSE(none.loaded());
  const std::string tiff = plugin_imencode(".tif", iotest::random_image(4, 4, CV_8UC3));
  ASSERT_FALSE(tiff.empty());
  cv::Mat image;
  EXPECT_EQ(error_of([&] { decode_other(plugin_span(tiff), image, {}, "'x.tif'", none); }),
            "cannot decode 'x.tif': not PNG, JPEG or netpbm, and the imgcodecs plug-in "
            "eq_imgcodecs.so was not found (searched: /nonexistent/a, /nonexistent/b)");
  EXPECT_EQ(error_of([&] { decode_other(plugin_span("<html>"), image, {}, "'x'", none); }),
            "cannot decode 'x': not PNG, JPEG or netpbm (it starts with bytes 3c 68 74 6d), and "
            "the imgcodecs plug-in eq_imgcodecs.so was not found (searched: /nonexistent/a, "
            "/nonexistent/b)");
}

TEST(IoPlugin, APluginThatDoesNotLoadIsNamed) {
  const std::string dir = iotest::temp_dir();
  iotest::write_file(dir + "/eq_imgcodecs.so", "not a shared object");
  const ImgcodecsPlugin broken = load_imgcodecs_plugin({dir});
  EXPECT_FALSE(broken.loaded());
  EXPECT_EQ(broken.problem.rfind("the imgcodecs plug-in eq_imgcodecs.so could not be loaded (" +
                                     dir + "/eq_imgcodecs.so",
                                 0),
            0u)
      << broken.problem;
}

TEST(IoPlugin, TiffImagesMatchImread) {
  REQUIRE_CODEC_PLUGIN();
  if (!test::have_skimage()) {
    GTEST_SKIP() << "python3-skimage's sample images are not installed";
  }
  for (const char* name : {"chessboard_GRAY_U16.tif", "chessboard_GRAY_U16B.tif"}) {
    const std::string path = test::skimage_data_dir() + "/" + name;
    const cv::Mat expected = bgr_to_rgb(cv::imread(path, cv::IMREAD_UNCHANGED));
    FrameReader reader(path);
    const auto frame = reader.next();
    ASSERT_TRUE(frame) << name;
    EXPECT_EQ(frame->format, Format::other);
    EXPECT_EQ(frame->image.type(), expected.type()) << name;
    EXPECT_EQ(max_difference(frame->image, expected), 0) << name;
    EXPECT_FALSE(reader.next());
    // The TIFF header's size is read without decoding.
    const ForeignHeader header = probe_foreign(plugin_span(iotest::read_file(path)));
    EXPECT_EQ(header.kind, "TIFF");
    EXPECT_EQ(header.width, static_cast<std::uint64_t>(expected.cols)) << name;
    EXPECT_EQ(header.height, static_cast<std::uint64_t>(expected.rows)) << name;
  }
  const auto u16 = read_image_file(test::skimage_data_dir() + "/chessboard_GRAY_U16.tif");
  EXPECT_EQ(u16.image.type(), CV_16UC1);
  // Colour TIFFs come back in RGB(A) order. (Not float RGB: imgcodecs 4.6 does not read its own
  // float RGB TIFFs back in the order it wrote them, so it cannot serve as the oracle there.)
  for (int type : {CV_8UC3, CV_16UC3, CV_16UC4}) {
    const cv::Mat bgr = iotest::random_image(7, 9, type, 3);
    const Frame frame = decode_image(plugin_span(plugin_imencode(".tif", bgr)));
    EXPECT_EQ(max_difference(frame.image, bgr_to_rgb(bgr)), 0) << type;
  }
}

TEST(IoPlugin, BmpAndWebpComeBackInRgbOrder) {
  REQUIRE_CODEC_PLUGIN();
  const cv::Mat bgr = iotest::random_image(13, 10, CV_8UC3, 4);
  const Frame bmp = decode_image(plugin_span(plugin_imencode(".bmp", bgr)));
  EXPECT_EQ(max_difference(bmp.image, bgr_to_rgb(bgr)), 0);
  const std::string webp = plugin_imencode(".webp", bgr, {cv::IMWRITE_WEBP_QUALITY, 101});
  if (webp.empty()) {
    GTEST_SKIP() << "this OpenCV writes no WebP";
  }
  const Frame lossless = decode_image(plugin_span(webp));
  EXPECT_EQ(max_difference(lossless.image, bgr_to_rgb(bgr)), 0);
  const ForeignHeader header = probe_foreign(plugin_span(webp));
  EXPECT_EQ(header.kind, "WebP");
  EXPECT_EQ(header.width, 10u);
  EXPECT_EQ(header.height, 13u);
  const ForeignHeader lossy =
      probe_foreign(plugin_span(plugin_imencode(".webp", bgr, {cv::IMWRITE_WEBP_QUALITY, 80})));
  EXPECT_EQ(lossy.width, 10u);
  EXPECT_EQ(lossy.height, 13u);
}

TEST(IoPlugin, HugeHeadersAreRefusedBeforeDecoding) {
  std::string bmp = plugin_imencode(".bmp", iotest::random_image(4, 4, CV_8UC3));
  ASSERT_GT(bmp.size(), 26u);
  for (int at : {18, 22}) {             // BITMAPINFOHEADER width and height, little-endian
    bmp[at] = static_cast<char>(0xa0);  // 100000 = 0x186a0
    bmp[at + 1] = static_cast<char>(0x86);
    bmp[at + 2] = static_cast<char>(0x01);
    bmp[at + 3] = 0;
  }
  cv::Mat image;
  EXPECT_EQ(error_of([&] { decode_other(plugin_span(bmp), image, {}, "'x.bmp'"); }),
            "'x.bmp' announces 100000x100000 pixels (10000000000), more than the limit of "
            "268435456 pixels");
}

TEST(IoPlugin, DecodedSizeIsCheckedAgainstTheLimit) {
  REQUIRE_CODEC_PLUGIN();
  // GIF-like unknown header sizes: use a TIFF whose probe we defeat by limits on the decode.
  const std::string tiff = plugin_imencode(".tif", iotest::random_image(10, 10, CV_8UC1));
  cv::Mat image;
  plugin::ImgcodecsResult result;
  imgcodecs_plugin().decode(reinterpret_cast<const unsigned char*>(tiff.data()), tiff.size(), 99,
                            &image, &result);
  EXPECT_EQ(result.status, plugin::kImgcodecsTooLarge);
  EXPECT_EQ(result.width, 10u);
  EXPECT_EQ(result.height, 10u);
  EXPECT_TRUE(image.empty());
}

TEST(IoPlugin, BytesOfNoKnownFormatAreNotAnImage) {
  REQUIRE_CODEC_PLUGIN();
  const std::string path = iotest::temp_dir() + "/x";
  iotest::write_file(path, "<html><body>not an image</body></html>");
  EXPECT_EQ(error_of([&] { FrameReader(path).next(); }),
            quote(path) + " is not an image eq-tools can read (starts with bytes 3c 68 74 6d)");
  // A damaged file of a known format says what it seemed to be.
  std::string tiff = plugin_imencode(".tif", iotest::random_image(8, 8, CV_8UC3));
  tiff.resize(12);
  cv::Mat image;
  EXPECT_EQ(error_of([&] {
              decode_other(plugin_span(tiff), image, {}, "'x.tif'");
            }).rfind("cannot decode 'x.tif' (TIFF): ", 0),
            0u);
}

TEST(IoPlugin, AnOtherFormatMayEndAStream) {
  REQUIRE_CODEC_PLUGIN();
  const cv::Mat first = iotest::random_image(3, 3, CV_8UC1, 1);
  const cv::Mat bgr = iotest::random_image(5, 4, CV_8UC3, 2);
  const std::string path = iotest::temp_dir() + "/png-then-bmp";
  iotest::write_file(path, encode(first, {Format::png}) + plugin_imencode(".bmp", bgr));
  FrameReader reader(path);
  ASSERT_TRUE(reader.next());
  const auto second = reader.next();
  ASSERT_TRUE(second);
  EXPECT_EQ(max_difference(second->image, bgr_to_rgb(bgr)), 0);
  EXPECT_FALSE(reader.next());
}

}  // namespace
}  // namespace eq::io
