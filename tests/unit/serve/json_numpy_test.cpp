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

TEST(JsonNumpy, RefusesBadArraysBeforeDecoding) {
  // 6 bytes of data for a shape of 7 bytes; a dtype numpy has but the servers never send; a
  // character outside the alphabet; a shape over the limit; a negative axis; no dtype.
  EXPECT_THROW(eq::serve::decode_numpy_object(numpy("AQIDBAUG", "|u1", {7}), kNoLimit, "/x"),
               eq::Error);
  EXPECT_THROW(eq::serve::decode_numpy_object(numpy("AQIDBAUG", "<c8", {1}), kNoLimit, "/x"),
               eq::Error);
  EXPECT_THROW(eq::serve::decode_numpy_object(numpy("AQID!AUG", "|u1", {6}), kNoLimit, "/x"),
               eq::Error);
  EXPECT_THROW(
      eq::serve::decode_numpy_object(numpy("AQIDBAUG", "|u1", {1000000, 1000000}), 1 << 20, "/x"),
      eq::Error);
  EXPECT_THROW(eq::serve::decode_numpy_object(numpy("AQIDBAUG", "|u1", {-6}), kNoLimit, "/x"),
               eq::Error);
  EXPECT_THROW(eq::serve::decode_numpy_object(OJson{{"__numpy__", "AQIDBAUG"}}, kNoLimit, "/x"),
               eq::Error);
  try {
    eq::serve::decode_numpy_object(numpy("AQIDBAUG", ">f4", {1}), kNoLimit, "/image");
    FAIL() << "a big-endian dtype was accepted";
  } catch (const eq::Error& e) {
    EXPECT_NE(std::string(e.what()).find("'>f4'"), std::string::npos) << e.what();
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
  NdArray rgb{"|u1", {1, 2, 3}, std::string("\x01\x02\x03\x04\x05\x06", 6)};
  const cv::Mat image = eq::serve::to_image(rgb, "/image");
  ASSERT_EQ(image.type(), CV_8UC3);
  EXPECT_EQ(image.at<cv::Vec3b>(0, 1), cv::Vec3b(4, 5, 6));
  EXPECT_EQ(eq::serve::from_image(image, true).data, rgb.data);
  EXPECT_EQ(eq::serve::from_image(image, true).shape, rgb.shape);
  NdArray grey{"|u1", {2, 2, 1}, std::string(4, '\x07')};
  EXPECT_EQ(eq::serve::from_image(eq::serve::to_image(grey, "/g"), true).shape, grey.shape);
  EXPECT_THROW(eq::serve::to_image(NdArray{"<f4", {1, 1, 3}, std::string(12, '\0')}, "/x"),
               eq::Error);
  EXPECT_THROW(eq::serve::to_image(NdArray{"|u1", {1, 1, 5}, std::string(5, '\0')}, "/x"),
               eq::Error);
}

}  // namespace
