// eq-serve's msgpack-numpy codec (lib/eq/serve/msgpack_numpy.hpp) against bytes that Python's
// msgpack (Debian's python3-msgpack 1.0) packed with tests/cli/serve/msgpacknp.py, written from
// openpi_client/msgpack_numpy.py: an independent encoder. Each message was printed as hex by
//   /usr/bin/python3 -c 'import sys; sys.path.insert(0, "tests/cli/serve"); import msgpacknp,
//     numpy as np; print(msgpacknp.packb(OBJ).hex())'
// with OBJ given above each constant.
#include <gtest/gtest.h>

#include <limits>
#include <string>

#include "eq/error.hpp"
#include "eq/serve/msgpack_numpy.hpp"

namespace {

using OJson = nlohmann::ordered_json;
using eq::serve::MemberPath;
using eq::serve::MsgpackDocument;
using eq::serve::NdArray;

MemberPath P(const std::string& text) {
  return MemberPath::parse(text);
}

constexpr std::size_t kNoLimit = std::numeric_limits<std::size_t>::max();

std::string msgpack_test_bytes(const std::string& hex) {
  std::string bytes;
  for (std::size_t i = 0; i + 1 < hex.size(); i += 2) {
    bytes.push_back(static_cast<char>(std::stoi(hex.substr(i, 2), nullptr, 16)));
  }
  return bytes;
}

// {"actions": np.array([[1.5, -2.0], [0.25, 3.0]], np.float32),
//  "server_timing": {"infer_ms": 1.25}}   (an openpi answer)
const std::string kAnswer = msgpack_test_bytes(
    "82a7616374696f6e7384c40b5f5f6e6461727261795f5fc3c40464617461c4100000c03f000000c00000803e000040"
    "40c4056474797065a33c6634c4057368617065920202ad7365727665725f74696d696e6781a8696e6665725f6d73cb"
    "3ff4000000000000");
// The same with the actions [[-2.0, 1.5], [3.0, 0.25]].
const std::string kAnswerSwapped = msgpack_test_bytes(
    "82a7616374696f6e7384c40b5f5f6e6461727261795f5fc3c40464617461c410000000c00000c03f00004040000080"
    "3e"
    "c4056474797065a33c6634c4057368617065920202ad7365727665725f74696d696e6781a8696e6665725f6d73cb3f"
    "f4000000000000");
// {"observation/image": np.arange(12, dtype=np.uint8).reshape(2, 2, 3), "prompt": "pick",
//  "observation/state": np.float32(0.5), "n": -3}   (a request: an array, a string, a numpy
//  scalar, a negative integer)
const std::string kRequest = msgpack_test_bytes(
    "84b16f62736572766174696f6e2f696d61676584c40b5f5f6e6461727261795f5fc3c40464617461c40c0001020304"
    "05060708090a0bc4056474797065a37c7531c405736861706593020203a670726f6d7074a47069636bb16f62736572"
    "76"
    "6174696f6e2f737461746583c40d5f5f6e7067656e657269635f5fc3c40464617461cb3fe0000000000000c4056474"
    "79"
    "7065a33c6634a16efd");
// The same with the image np.rot90(...).copy(): [[[3, 4, 5], [9, 10, 11]], [[0, 1, 2], [6, 7, 8]]].
const std::string kRequestTurned = msgpack_test_bytes(
    "84b16f62736572766174696f6e2f696d61676584c40b5f5f6e6461727261795f5fc3c40464617461c40c03040509"
    "0a0b000102060708c4056474797065a37c7531c405736861706593020203a670726f6d7074a47069636bb16f6273"
    "6572766174696f6e2f737461746583c40d5f5f6e7067656e657269635f5fc3c40464617461cb3fe0000000000000"
    "c4056474797065a33c6634a16efd");

// {"images": {"cam_high": np.arange(12, dtype=np.uint8).reshape(3, 2, 2),
//             "cam_left_wrist": np.zeros((3, 1, 1), np.uint8)},
//  "state": np.array([0.5, -1.0]), "prompt": "fold"}   (openpi's ALOHA request: nested, channels
//  first, a float64 state)
const std::string kAloha = msgpack_test_bytes(
    "83a6696d6167657382a863616d5f6869676884c40b5f5f6e6461727261795f5fc3c40464617461c40c0001020304"
    "05060708090a0bc4056474797065a37c7531c405736861706593030202ae63616d5f6c6566745f777269737484c4"
    "0b5f5f6e6461727261795f5fc3c40464617461c403000000c4056474797065a37c7531c405736861706593030101"
    "a5737461746584c40b5f5f6e6461727261795f5fc3c40464617461c410000000000000e03f000000000000f0bfc4"
    "056474797065a33c6638c40573686170659102a670726f6d7074a4666f6c64");
// The same with cam_high's rows swapped: cam_high[:, ::-1, :].
const std::string kAlohaSwapped = msgpack_test_bytes(
    "83a6696d6167657382a863616d5f6869676884c40b5f5f6e6461727261795f5fc3c40464617461c40c0203000106"
    "0704050a0b0809c4056474797065a37c7531c405736861706593030202ae63616d5f6c6566745f777269737484c4"
    "0b5f5f6e6461727261795f5fc3c40464617461c403000000c4056474797065a37c7531c405736861706593030101"
    "a5737461746584c40b5f5f6e6461727261795f5fc3c40464617461c410000000000000e03f000000000000f0bfc4"
    "056474797065a33c6638c40573686170659102a670726f6d7074a4666f6c64");
// np.array([[1.5, -2.0]], np.float32)   (vLLM-Omni's answer: a bare chunk)
const std::string kBareChunk = msgpack_test_bytes(
    "84c40b5f5f6e6461727261795f5fc3c40464617461c4080000c03f000000c0c4056474797065a33c6634c4057368"
    "617065920102");

TEST(MsgpackNumpy, NestedPathsBareArraysAndImages) {
  const MsgpackDocument aloha(kAloha, kNoLimit);
  EXPECT_TRUE(aloha.has_array(P("/images/cam_high")));
  EXPECT_FALSE(aloha.has(P("/images/cam_low")));
  EXPECT_FALSE(aloha.has(P("images/cam_high")));  // a top-level key, which there is not
  EXPECT_EQ(aloha.array(P("/images/cam_high")).shape, (std::vector<std::int64_t>{3, 2, 2}));
  EXPECT_EQ(aloha.string(P("/prompt")), std::optional<std::string>("fold"));
  // uint8 arrays of 2 or 3 axes, in order; the float64 state is none.
  EXPECT_EQ(aloha.image_pointers(),
            (std::vector<std::string>{"/images/cam_high", "/images/cam_left_wrist"}));
  const NdArray swapped{
      "|u1", {3, 2, 2}, std::string("\x02\x03\x00\x01\x06\x07\x04\x05\x0a\x0b\x08\x09", 12)};
  EXPECT_EQ(aloha.pack_with({{P("/images/cam_high"), swapped}}), kAlohaSwapped);
  const MsgpackDocument bare(kBareChunk, kNoLimit);
  EXPECT_TRUE(bare.is_array());
  EXPECT_EQ(bare.to_json(), OJson::parse("[[1.5, -2.0]]"));
  EXPECT_EQ(bare.repack(OJson::parse("[[1.5, -2.0]]")), kBareChunk);
  EXPECT_TRUE(bare.image_pointers().empty());
}

TEST(MsgpackNumpy, NamesTheValuesHeldInSinglePrecision) {
  // The float32 chunk, not the float64 timing.
  EXPECT_EQ(MsgpackDocument(kAnswer, kNoLimit).float32_pointers(),
            std::vector<std::string>{"/actions"});
  // A float32 numpy scalar, its key's slash escaped; not the uint8 image nor the integer.
  EXPECT_EQ(MsgpackDocument(kRequest, kNoLimit).float32_pointers(),
            std::vector<std::string>{"/observation~1state"});
  EXPECT_EQ(MsgpackDocument(kBareChunk, kNoLimit).float32_pointers(), std::vector<std::string>{""});
  EXPECT_TRUE(MsgpackDocument(kAloha, kNoLimit).float32_pointers().empty());
}

TEST(MsgpackNumpy, ReadsWhatPythonPacked) {
  const MsgpackDocument answer(kAnswer, kNoLimit);
  ASSERT_TRUE(answer.is_map());
  EXPECT_TRUE(answer.has_array(P("actions")));
  EXPECT_FALSE(answer.has_array(P("server_timing")));
  EXPECT_EQ(answer.to_json(), OJson::parse(R"({"actions": [[1.5, -2.0], [0.25, 3.0]],
                             "server_timing": {"infer_ms": 1.25}})"));
  const NdArray actions = answer.array(P("actions"));
  EXPECT_EQ(actions.dtype, "<f4");
  EXPECT_EQ(actions.shape, (std::vector<std::int64_t>{2, 2}));

  const MsgpackDocument request(kRequest, kNoLimit);
  EXPECT_EQ(request.string(P("prompt")), std::optional<std::string>("pick"));
  EXPECT_EQ(request.string(P("observation/image")), std::nullopt);
  EXPECT_FALSE(request.has(P("observation/wrist_image")));
  const NdArray image = request.array(P("observation/image"));
  EXPECT_EQ(image.dtype, "|u1");
  EXPECT_EQ(image.shape, (std::vector<std::int64_t>{2, 2, 3}));
  EXPECT_EQ(image.data, std::string("\x00\x01\x02\x03\x04\x05\x06\x07\x08\x09\x0a\x0b", 12));
  EXPECT_EQ(request.to_json(), OJson::parse(R"({"observation/image": [[[0, 1, 2], [3, 4, 5]],
                                                                     [[6, 7, 8], [9, 10, 11]]],
                                               "prompt": "pick", "observation/state": 0.5,
                                               "n": -3})"));
  EXPECT_THROW(static_cast<void>(request.array(P("prompt"))), eq::Error);
}

TEST(MsgpackNumpy, RepacksAsPythonPacks) {
  // The mapped values go back in the original's dtype and msgpack types, byte for byte what
  // Python packs for the mapped answer; members the values lack are copied.
  const MsgpackDocument answer(kAnswer, kNoLimit);
  EXPECT_EQ(answer.repack(OJson::parse(R"({"actions": [[-2.0, 1.5], [3.0, 0.25]],
                                           "server_timing": {"infer_ms": 1.25}})")),
            kAnswerSwapped);
  EXPECT_EQ(answer.repack(OJson::parse(R"({"actions": [[-2.0, 1.5], [3.0, 0.25]]})")),
            kAnswerSwapped);
  EXPECT_EQ(answer.repack(answer.to_json()), kAnswer);
  // A value that does not fit the array's shape names its place.
  try {
    static_cast<void>(answer.repack(OJson::parse(R"({"actions": [[1.0, 2.0]]})")));
    FAIL() << "a short chunk was repacked";
  } catch (const eq::Error& e) {
    EXPECT_NE(std::string(e.what()).find("/actions"), std::string::npos) << e.what();
  }

  const MsgpackDocument request(kRequest, kNoLimit);
  const NdArray turned{
      "|u1", {2, 2, 3}, std::string("\x03\x04\x05\x09\x0a\x0b\x00\x01\x02\x06\x07\x08", 12)};
  EXPECT_EQ(request.pack_with({{P("observation/image"), turned}}), kRequestTurned);
  EXPECT_EQ(request.pack_with({}), kRequest);
}

TEST(MsgpackNumpy, RefusesWhatIsNotOneMessageOrOverTheLimit) {
  EXPECT_THROW(MsgpackDocument(kAnswer.substr(0, kAnswer.size() - 3), kNoLimit), eq::Error);
  EXPECT_THROW(MsgpackDocument(kAnswer + "\x01", kNoLimit), eq::Error);
  EXPECT_THROW(MsgpackDocument(std::string("\xc1", 1), kNoLimit), eq::Error);
  // The 16 bytes of actions are over a limit of 8 bytes: refused while unpacking.
  EXPECT_THROW(MsgpackDocument(kAnswer, 8), eq::Error);
  // An array whose data does not match its shape: 12 bytes for [2, 2, 3] are declared [2, 2, 2].
  std::string bad = kRequest;
  const std::string shape = msgpack_test_bytes("93020203");
  bad.replace(bad.find(shape), shape.size(), msgpack_test_bytes("93020202"));
  const MsgpackDocument wrong(bad, kNoLimit);
  try {
    static_cast<void>(wrong.array(P("observation/image")));
    FAIL() << "a mismatched array was read";
  } catch (const eq::Error& e) {
    EXPECT_NE(std::string(e.what()).find("observation/image"), std::string::npos) << e.what();
  }
}

}  // namespace
