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
using eq::serve::MsgpackDocument;
using eq::serve::NdArray;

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

TEST(MsgpackNumpy, ReadsWhatPythonPacked) {
  const MsgpackDocument answer(kAnswer, kNoLimit);
  ASSERT_TRUE(answer.is_map());
  EXPECT_TRUE(answer.has_array("actions"));
  EXPECT_FALSE(answer.has_array("server_timing"));
  EXPECT_EQ(answer.to_json(), OJson::parse(R"({"actions": [[1.5, -2.0], [0.25, 3.0]],
                             "server_timing": {"infer_ms": 1.25}})"));
  const NdArray actions = answer.array("actions");
  EXPECT_EQ(actions.dtype, "<f4");
  EXPECT_EQ(actions.shape, (std::vector<std::int64_t>{2, 2}));

  const MsgpackDocument request(kRequest, kNoLimit);
  EXPECT_EQ(request.string("prompt"), std::optional<std::string>("pick"));
  EXPECT_EQ(request.string("observation/image"), std::nullopt);
  EXPECT_FALSE(request.has("observation/wrist_image"));
  const NdArray image = request.array("observation/image");
  EXPECT_EQ(image.dtype, "|u1");
  EXPECT_EQ(image.shape, (std::vector<std::int64_t>{2, 2, 3}));
  EXPECT_EQ(image.data, std::string("\x00\x01\x02\x03\x04\x05\x06\x07\x08\x09\x0a\x0b", 12));
  EXPECT_EQ(request.to_json(), OJson::parse(R"({"observation/image": [[[0, 1, 2], [3, 4, 5]],
                                                                     [[6, 7, 8], [9, 10, 11]]],
                                               "prompt": "pick", "observation/state": 0.5,
                                               "n": -3})"));
  EXPECT_THROW(static_cast<void>(request.array("prompt")), eq::Error);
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
  EXPECT_EQ(request.pack_with({{"observation/image", turned}}), kRequestTurned);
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
    static_cast<void>(wrong.array("observation/image"));
    FAIL() << "a mismatched array was read";
  } catch (const eq::Error& e) {
    EXPECT_NE(std::string(e.what()).find("/observation/image"), std::string::npos) << e.what();
  }
}

}  // namespace
