// CRC-32C and the TFRecord framing (lib/eq/dataset/crc32c.hpp, tfrecord.hpp). The CRC oracles
// are the standard check value and the test vectors of RFC 3720 (iSCSI), appendix B.4; the
// framing's own oracle, shards written by Python, is tests/cli/dataset_rlds.sh.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "eq/dataset/crc32c.hpp"
#include "eq/dataset/tfrecord.hpp"
#include "eq/error.hpp"

#include "io_support.hpp"

namespace eq::dataset {
namespace {

TEST(DatasetCrc32c, StandardVectors) {
  EXPECT_EQ(crc32c("123456789"), 0xE3069283u);
  EXPECT_EQ(crc32c(std::string(32, '\0')), 0x8A9136AAu);
  EXPECT_EQ(crc32c(std::string(32, '\xff')), 0x62A8AB43u);
  std::string ascending, descending;
  for (int i = 0; i < 32; ++i) {
    ascending.push_back(static_cast<char>(i));
    descending.push_back(static_cast<char>(31 - i));
  }
  EXPECT_EQ(crc32c(ascending), 0x46DD794Eu);
  EXPECT_EQ(crc32c(descending), 0x113FDB5Cu);
  EXPECT_EQ(crc32c(""), 0u);
}

TEST(DatasetCrc32c, ExtendEqualsTheWhole) {
  const std::string text = "the quick brown fox jumps over the lazy dog";
  for (std::size_t cut = 0; cut <= text.size(); cut += 7)
    EXPECT_EQ(crc32c_extend(crc32c(text.substr(0, cut)), text.substr(cut)), crc32c(text));
}

// Bit by bit, as the polynomial says: the oracle of the table and instruction forms.
std::uint32_t crc32c_bitwise(std::string_view data) {
  std::uint32_t crc = 0xFFFFFFFFu;
  for (const char c : data) {
    crc ^= static_cast<unsigned char>(c);
    for (int bit = 0; bit < 8; ++bit)
      crc = (crc & 1u) ? (crc >> 1) ^ 0x82F63B78u : crc >> 1;
  }
  return ~crc;
}

TEST(DatasetCrc32c, EveryFormEqualsTheBitwiseOneAtEveryLengthAndAlignment) {
  std::string bytes(300, '\0');
  std::uint32_t state = 12345u;
  for (auto& b : bytes) {
    state = state * 1664525u + 1013904223u;
    b = static_cast<char>(state >> 24);
  }
  EXPECT_EQ(crc32c_extend_portable(0, "123456789"), 0xE3069283u);
  for (std::size_t offset = 0; offset < 8; ++offset) {
    for (std::size_t length = 0; offset + length <= bytes.size(); length += 1 + length / 8) {
      const std::string_view piece(bytes.data() + offset, length);
      const std::uint32_t expected = crc32c_bitwise(piece);
      ASSERT_EQ(crc32c(piece), expected) << "offset " << offset << " length " << length;
      ASSERT_EQ(crc32c_extend_portable(0, piece), expected)
          << "offset " << offset << " length " << length;
      const std::size_t cut = length / 3;
      ASSERT_EQ(crc32c_extend(crc32c(piece.substr(0, cut)), piece.substr(cut)), expected);
      ASSERT_EQ(crc32c_extend_portable(crc32c_extend_portable(0, piece.substr(0, cut)),
                                       piece.substr(cut)),
                expected);
    }
  }
}

TEST(DatasetCrc32c, MaskIsInvertibleAndRotates) {
  for (std::uint32_t c : {0u, 1u, 0xE3069283u, 0xFFFFFFFFu, 0x80000000u})
    EXPECT_EQ(unmask_crc(mask_crc(c)), c);
  EXPECT_EQ(mask_crc(0), 0xa282ead8u);
  EXPECT_EQ(mask_crc(1u << 15), 0xa282ead8u + 1u);
}

std::string write_records(const std::string& path, const std::vector<std::string>& records) {
  TfRecordWriter writer(path, true, false);
  for (const auto& r : records)
    writer.write(r);
  writer.commit();
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void put_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

std::string read_error(const std::string& path) {
  try {
    TfRecordReader reader(path);
    while (reader.next()) {
    }
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(DatasetTfRecord, RoundTripAndLayout) {
  const std::string dir = iotest::temp_dir();
  const std::string path = dir + "/a.tfrecord";
  const std::vector<std::string> records = {"", "x", std::string(70000, 'y'), "last"};
  const std::string bytes = write_records(path, records);
  ASSERT_EQ(bytes.size(), 16 * 4 + 0 + 1 + 70000 + 4);
  // The first record: length 0 (8 bytes), masked CRC of those bytes, masked CRC of nothing.
  EXPECT_EQ(bytes.substr(0, 8), std::string(8, '\0'));
  EXPECT_EQ(bytes.substr(12, 4), std::string("\xd8\xea\x82\xa2", 4));  // mask(crc32c("")) LE
  TfRecordReader reader(path);
  for (std::size_t i = 0; i < records.size(); ++i) {
    auto got = reader.next();
    ASSERT_TRUE(got);
    EXPECT_EQ(*got, records[i]);
    EXPECT_EQ(reader.index(), static_cast<long>(i));
  }
  EXPECT_FALSE(reader.next());
}

TEST(DatasetTfRecord, DamageIsNamedByRecordAndByte) {
  const std::string dir = iotest::temp_dir();
  const std::string good = write_records(dir + "/good", {"first", "second record"});
  const std::string second = "record 1 at byte 21";  // 16 + 5 bytes of the first record
  std::string bad = good;
  bad[21 + 12 + 3] ^= 1;  // a data byte of record 1
  put_bytes(dir + "/data", bad);
  EXPECT_EQ(read_error(dir + "/data"),
            "'" + dir + "/data' " + second + " has a bad data CRC (the file is corrupted)");
  bad = good;
  bad[21 + 2] ^= 4;  // its length
  put_bytes(dir + "/length", bad);
  EXPECT_EQ(read_error(dir + "/length"),
            "'" + dir + "/length' " + second + " has a bad length CRC (the file is corrupted)");
  put_bytes(dir + "/cut", good.substr(0, good.size() - 3));
  EXPECT_EQ(read_error(dir + "/cut"),
            "'" + dir + "/cut' " + second + " is cut short: 14 of 17 bytes after its header");
  put_bytes(dir + "/header", good.substr(0, 21 + 5));
  EXPECT_EQ(read_error(dir + "/header"),
            "'" + dir + "/header' " + second + " is cut short: 5 of 12 header bytes");
  EXPECT_EQ(read_error(dir + "/good"), "");
}

TEST(DatasetTfRecord, HugeLengthIsRefusedBeforeAllocating) {
  const std::string dir = iotest::temp_dir();
  put_bytes(dir + "/huge", tfrecord_header(std::uint64_t(1) << 60) + "xx");
  EXPECT_NE(read_error(dir + "/huge").find("announces 1152921504606846976 bytes"),
            std::string::npos);
}

}  // namespace
}  // namespace eq::dataset
