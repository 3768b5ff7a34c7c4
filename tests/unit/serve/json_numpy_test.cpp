// eq-serve's json-numpy codec (lib/eq/serve/json_numpy.hpp, ndarray.hpp, base64.hpp). The
// expected base64 strings were made by numpy and Python's base64 module (an independent
// encoder), e.g. base64.b64encode(np.array([1.5, -2.25, 3], np.float32).tobytes()).
#include <gtest/gtest.h>

#include <limits>

#include "eq/error.hpp"
#include "eq/serve/base64.hpp"
#include "eq/serve/json_numpy.hpp"
#include "eq/serve/ndarray.hpp"

namespace {

using OJson = nlohmann::ordered_json;
using eq::serve::NdArray;

constexpr std::size_t kNoLimit = std::numeric_limits<std::size_t>::max();

OJson numpy(const std::string& data, const std::string& dtype, const OJson& shape) {
  return OJson{{"__numpy__", data}, {"dtype", dtype}, {"shape", shape}};
}

TEST(JsonNumpy, DecodesWhatNumpyEncoded) {
  const NdArray a =
      eq::serve::decode_numpy_object(numpy("AADAPwAAEMAAAEBA", "<f4", {3}), kNoLimit, "/a");
  EXPECT_EQ(eq::serve::to_json(a), OJson({1.5, -2.25, 3.0}));
  const NdArray b =
      eq::serve::decode_numpy_object(numpy("AQIDBAUG", "|u1", {2, 3}), kNoLimit, "/b");
  EXPECT_EQ(eq::serve::to_json(b), OJson({{1, 2, 3}, {4, 5, 6}}));
  const NdArray c = eq::serve::decode_numpy_object(numpy("+f8sAQ==", "<i2", {2}), kNoLimit, "/c");
  EXPECT_EQ(eq::serve::to_json(c), OJson({-7, 300}));
  const NdArray d =
      eq::serve::decode_numpy_object(numpy("mpmZmZmZuT8=", "<f8", OJson::array()), kNoLimit, "/d");
  EXPECT_EQ(eq::serve::to_json(d), OJson(0.1));
}

TEST(JsonNumpy, EncodesAsNumpyDoes) {
  const NdArray a = eq::serve::from_json(OJson({1.5, -2.25, 3.0}), "<f4", {3}, "/a");
  EXPECT_EQ(eq::serve::encode_numpy_object(a), numpy("AADAPwAAEMAAAEBA", "<f4", {3}));
  const NdArray c = eq::serve::from_json(OJson({-7, 300}), "<i2", {2}, "/c");
  EXPECT_EQ(eq::serve::encode_numpy_object(c)["__numpy__"], "+f8sAQ==");
}

TEST(JsonNumpy, UnpackAndPackEveryArrayOfADocument) {
  OJson doc = {{"chunk", OJson::array({numpy("AADAPwAAEMAAAEBA", "<f4", {3}),
                                       numpy("AADAPwAAEMAAAEBA", "<f4", {3})})},
               {"note", "kept"}};
  const OJson original = doc;
  const auto slots = eq::serve::unpack_numpy(doc, kNoLimit);
  ASSERT_EQ(slots.size(), 2u);
  EXPECT_EQ(slots[1].pointer.to_string(), "/chunk/1");
  EXPECT_EQ(doc["chunk"][1], OJson({1.5, -2.25, 3.0}));
  eq::serve::pack_numpy(doc, slots);
  EXPECT_EQ(doc, original);
}

TEST(JsonNumpy, Float32RoundsToNearestAndIntegersMustFit) {
  const NdArray a = eq::serve::from_json(OJson({0.1}), "<f4", {1}, "/a");
  EXPECT_EQ(eq::serve::to_json(a)[0].get<double>(), static_cast<double>(0.1f));
  EXPECT_THROW(eq::serve::from_json(OJson({300}), "|u1", {1}, "/b"), eq::Error);
  EXPECT_THROW(eq::serve::from_json(OJson({1, 2}), "<f4", {3}, "/c"), eq::Error);
}

TEST(JsonNumpy, RefusesBadArraysAsJsonNumpyDoes) {
  // What json-numpy's object_hook cannot decode is NumpyDecodeError (FastAPI's 400): 6 bytes of
  // data for a shape of 7; a last group of 3 characters without padding; a shape of strings;
  // two sizes to infer; no dtype; a dtype numpy does not know; "__numpy__" not a string.
  using eq::serve::NumpyDecodeError;
  EXPECT_THROW(eq::serve::decode_numpy_object(numpy("AQIDBAUG", "|u1", {7}), kNoLimit, "/x"),
               NumpyDecodeError);
  EXPECT_THROW(eq::serve::decode_numpy_object(numpy("AQIDBAU", "|u1", {5}), kNoLimit, "/x"),
               NumpyDecodeError);
  EXPECT_THROW(eq::serve::decode_numpy_object(numpy("AQIDBAUG", "|u1", {"a"}), kNoLimit, "/x"),
               NumpyDecodeError);
  EXPECT_THROW(eq::serve::decode_numpy_object(numpy("AQIDBAUG", "|u1", {-1, -1}), kNoLimit, "/x"),
               NumpyDecodeError);
  EXPECT_THROW(eq::serve::decode_numpy_object(OJson{{"__numpy__", "AQIDBAUG"}, {"shape", {6}}},
                                              kNoLimit, "/x"),
               NumpyDecodeError);
  EXPECT_THROW(eq::serve::decode_numpy_object(numpy("AQIDBAUG", "<q9", {6}), kNoLimit, "/x"),
               NumpyDecodeError);
  EXPECT_THROW(eq::serve::decode_numpy_object(
                   OJson{{"__numpy__", 5}, {"dtype", "|u1"}, {"shape", {1}}}, kNoLimit, "/x"),
               NumpyDecodeError);
  // What numpy decodes but the proxy does not handle is eq::Error, not NumpyDecodeError (the
  // servers' handler fails on it: "error"): complex, big-endian.
  for (const char* dtype : {"<c8", ">f4"}) {
    try {
      eq::serve::decode_numpy_object(numpy("AQIDBAUGBwg=", dtype, {1}), kNoLimit, "/image");
      FAIL() << dtype << " was accepted";
    } catch (const NumpyDecodeError& e) {
      FAIL() << dtype << " is numpy's: " << e.what();
    } catch (const eq::Error& e) {
      EXPECT_NE(std::string(e.what()).find(dtype), std::string::npos) << e.what();
    }
  }
  // A shape over the limit is refused before decoding.
  EXPECT_THROW(
      eq::serve::decode_numpy_object(numpy("AQIDBAUG", "|u1", {1000000, 1000000}), 1 << 20, "/x"),
      eq::Error);
}

TEST(JsonNumpy, DecodesWhatJsonNumpyDecodes) {
  // Line breaks in the base64 (base64.encodebytes) are skipped; -1 infers a size; an empty
  // shape takes element 0 (json-numpy's scalar); numpy's names of uint8.
  const NdArray a =
      eq::serve::decode_numpy_object(numpy("AQID\nBAUG", "uint8", {-1, 2}), kNoLimit, "/a");
  EXPECT_EQ(a.shape, (std::vector<std::int64_t>{3, 2}));
  EXPECT_EQ(eq::serve::to_json(a), OJson({{1, 2}, {3, 4}, {5, 6}}));
  const NdArray s =
      eq::serve::decode_numpy_object(numpy("AADAPwAAEMA=", "<f4", OJson::array()), kNoLimit, "/s");
  EXPECT_TRUE(s.shape.empty());
  EXPECT_EQ(eq::serve::to_json(s), OJson(1.5));
}

TEST(Base64, DecodesAsPythonDoes) {
  // base64.b64decode (validate=False) on each text, printed by /usr/bin/python3 (3.11).
  const std::vector<std::pair<std::string, std::string>> ok = {
      {"AAAA", std::string(3, '\0')},
      {"AAA=", std::string(2, '\0')},
      {"AA==", std::string(1, '\0')},
      {"AAAA=", std::string(3, '\0')},
      {"AAAA==", std::string(3, '\0')},
      {"AAAA\nAA==", std::string(4, '\0')},
      {"AAAA!!AA==", std::string(4, '\0')},
      {"", ""},
      {"====", ""},
      {"AB=CD", std::string("\x00\x10\x83", 3)},
      {"AA==AAAA", std::string(1, '\0')},
      {"AAA=AAAA", std::string(2, '\0')},
      {"QQ==QQ==", "A"},
      {"QUFB=QUFB", "AAAAAA"}};
  for (const auto& [text, bytes] : ok) {
    EXPECT_EQ(eq::serve::decode_base64_python(text, kNoLimit, "t"), bytes) << text;
  }
  for (const char* text : {"AAA", "AA", "A", "AA=A", "A===", "AAAA\xc3\xa9"}) {
    EXPECT_THROW(eq::serve::decode_base64_python(text, kNoLimit, "t"), eq::Error) << text;
  }
}

TEST(Base64, RoundTripsEveryLengthAndRefusesBadText) {
  std::string bytes;
  for (int n = 0; n < 70; ++n) {
    const std::string text = eq::serve::encode_base64(bytes);
    EXPECT_EQ(text.size() % 4, 0u);
    EXPECT_EQ(text.find('\n'), std::string::npos);
    EXPECT_EQ(eq::serve::decode_base64(text, kNoLimit, "t"), bytes);
    bytes.push_back(static_cast<char>(n * 37));
  }
  EXPECT_THROW(eq::serve::decode_base64("AQI", kNoLimit, "t"), eq::Error);
  EXPECT_THROW(eq::serve::decode_base64("AQ I", kNoLimit, "t"), eq::Error);
  EXPECT_THROW(eq::serve::decode_base64("AQIDBAUG", 5, "t"), eq::Error);
}

TEST(NdArray, ImagesKeepTheirChannelOrderAndShape) {
  using eq::serve::ImageLayout;
  NdArray rgb{"|u1", {1, 2, 3}, std::string("\x01\x02\x03\x04\x05\x06", 6)};
  const auto read = eq::serve::to_image(rgb, ImageLayout::hwc, "/image");
  ASSERT_EQ(read.image.type(), CV_8UC3);
  EXPECT_EQ(read.image.at<cv::Vec3b>(0, 1), cv::Vec3b(4, 5, 6));
  EXPECT_EQ(eq::serve::from_image(read.image, ImageLayout::hwc, true).data, rgb.data);
  EXPECT_EQ(eq::serve::from_image(read.image, ImageLayout::hwc, true).shape, rgb.shape);
  // [1, 2, 3] could be H x W x C or C x H x W: detection refuses to guess.
  EXPECT_THROW(eq::serve::to_image(rgb, ImageLayout::detect, "/image"), eq::Error);
  NdArray grey{"|u1", {2, 2, 1}, std::string(4, '\x07')};
  EXPECT_EQ(eq::serve::from_image(eq::serve::to_image(grey, ImageLayout::hwc, "/g").image,
                                  ImageLayout::hwc, true)
                .shape,
            grey.shape);
  EXPECT_THROW(
      eq::serve::to_image(NdArray{"<f4", {1, 1, 3}, std::string(12, '\0')}, ImageLayout::hwc, "/x"),
      eq::Error);
  EXPECT_THROW(
      eq::serve::to_image(NdArray{"|u1", {1, 1, 5}, std::string(5, '\0')}, ImageLayout::hwc, "/x"),
      eq::Error);
}

TEST(NdArray, ChannelFirstImagesReadAndWriteAsPlanes) {
  // A 3 x 4 x 5 (C x H x W) array, value 100 c + 10 y + x at [c][y][x]: the oracle is that
  // formula, read back pixel by pixel.
  using eq::serve::ImageLayout;
  NdArray chw{"|u1", {3, 4, 5}, std::string(60, '\0')};
  for (int c = 0; c < 3; ++c)
    for (int y = 0; y < 4; ++y)
      for (int x = 0; x < 5; ++x)
        chw.data[static_cast<std::size_t>(c * 20 + y * 5 + x)] =
            static_cast<char>(c * 70 + y * 10 + x);
  const auto read = eq::serve::to_image(chw, ImageLayout::detect, "/cam");
  EXPECT_EQ(read.layout, ImageLayout::chw);
  ASSERT_EQ(read.image.rows, 4);
  ASSERT_EQ(read.image.cols, 5);
  ASSERT_EQ(read.image.channels(), 3);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 5; ++x)
      for (int c = 0; c < 3; ++c)
        EXPECT_EQ(read.image.at<cv::Vec3b>(y, x)[c], c * 70 + y * 10 + x);
  const NdArray back = eq::serve::from_image(read.image, ImageLayout::chw, true);
  EXPECT_EQ(back.shape, chw.shape);
  EXPECT_EQ(back.data, chw.data);
  // --layout hwc on it is refused (5 is not a channel count).
  EXPECT_THROW(eq::serve::to_image(chw, ImageLayout::hwc, "/cam"), eq::Error);
  // 224 x 224 x 3 is detected as H x W x C.
  NdArray hwc{"|u1", {224, 224, 3}, std::string(224 * 224 * 3, '\0')};
  EXPECT_EQ(eq::serve::to_image(hwc, ImageLayout::detect, "/x").layout, ImageLayout::hwc);
}

}  // namespace
