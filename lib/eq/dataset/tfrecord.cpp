#include "eq/dataset/tfrecord.hpp"

#include <cerrno>
#include <cstring>

#include "eq/dataset/crc32c.hpp"
#include "eq/error.hpp"

namespace eq::dataset {
namespace {

std::uint64_t tfrecord_load_le(const unsigned char* bytes, int count) {
  std::uint64_t value = 0;
  for (int i = count - 1; i >= 0; --i)
    value = (value << 8) | bytes[i];
  return value;
}

void tfrecord_store_le(std::string& out, std::uint64_t value, int count) {
  for (int i = 0; i < count; ++i)
    out.push_back(static_cast<char>((value >> (8 * i)) & 0xFFu));
}

}  // namespace

std::string tfrecord_header(std::uint64_t length) {
  std::string header;
  tfrecord_store_le(header, length, 8);
  tfrecord_store_le(header, mask_crc(crc32c(header)), 4);
  return header;
}

std::string tfrecord_footer(std::string_view data) {
  std::string footer;
  tfrecord_store_le(footer, mask_crc(crc32c(data)), 4);
  return footer;
}

TfRecordReader::TfRecordReader(const std::string& path, std::uint64_t max_record_bytes)
    : m_path(path), m_max_record_bytes(max_record_bytes) {
  m_file = std::fopen(path.c_str(), "rb");
  if (!m_file)
    throw Error("cannot open " + quote(path) + ": " + std::strerror(errno));
}

TfRecordReader::~TfRecordReader() {
  if (m_file)
    std::fclose(m_file);
}

std::string TfRecordReader::where() const {
  return quote(m_path) + " record " + std::to_string(m_index);
}

std::optional<std::string> TfRecordReader::next() {
  unsigned char header[12];
  const std::size_t got = std::fread(header, 1, sizeof header, m_file);
  if (std::ferror(m_file))
    throw Error("cannot read " + quote(m_path) + ": " + std::strerror(errno));
  if (got == 0)
    return std::nullopt;
  ++m_index;
  const std::string at = where() + " at byte " + std::to_string(m_offset);
  if (got < sizeof header) {
    throw Error(at + " is cut short: " + std::to_string(got) + " of 12 header bytes");
  }
  const std::uint64_t length = tfrecord_load_le(header, 8);
  const auto length_crc = static_cast<std::uint32_t>(tfrecord_load_le(header + 8, 4));
  const std::string_view length_bytes(reinterpret_cast<const char*>(header), 8);
  if (unmask_crc(length_crc) != crc32c(length_bytes))
    throw Error(at + " has a bad length CRC (the file is corrupted)");
  if (length > m_max_record_bytes) {
    throw Error(at + " announces " + std::to_string(length) + " bytes, more than the limit of " +
                std::to_string(m_max_record_bytes));
  }
  std::string data(static_cast<std::size_t>(length), '\0');
  const std::size_t read = std::fread(data.data(), 1, data.size(), m_file);
  unsigned char footer[4];
  const std::size_t footer_read = read == data.size() ? std::fread(footer, 1, 4, m_file) : 0;
  if (std::ferror(m_file))
    throw Error("cannot read " + quote(m_path) + ": " + std::strerror(errno));
  if (read < data.size() || footer_read < 4) {
    throw Error(at + " is cut short: " + std::to_string(read + footer_read) + " of " +
                std::to_string(length + 4) + " bytes after its header");
  }
  if (unmask_crc(static_cast<std::uint32_t>(tfrecord_load_le(footer, 4))) != crc32c(data))
    throw Error(at + " has a bad data CRC (the file is corrupted)");
  m_offset += 16 + length;
  return data;
}

TfRecordWriter::TfRecordWriter(const std::string& path, bool overwrite, bool sync)
    : m_file(path, overwrite, sync) {}

void TfRecordWriter::write(std::string_view record) {
  m_file.write(tfrecord_header(record.size()));
  m_file.write(record);
  m_file.write(tfrecord_footer(record));
}

void TfRecordWriter::commit() {
  m_file.commit();
}

}  // namespace eq::dataset
