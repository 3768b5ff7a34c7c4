#pragma once
// TFRecord files (tensorflow/core/lib/io/record_reader.cc, record_writer.cc): a sequence of
// records, each framed as
//   uint64 length (little-endian) | uint32 masked CRC-32C of those 8 bytes |
//   `length` bytes of data        | uint32 masked CRC-32C of the data
// (crc32c.hpp for the masking). Uncompressed files only (tfds writes RLDS shards uncompressed).
//
// TfRecordReader checks every record as it reads it and throws eq::Error naming the file, the
// record (counted from 0, as tf.data counts them) and its byte offset: a header or data cut
// short ("record 3 at byte 9120 is cut short: 5 of 12 header bytes"), a bad length or data
// CRC, a length above the limit (a corrupted length would otherwise ask for exabytes). A file
// that ends exactly after a record ends cleanly. Memory: one record at a time.
//
// TfRecordWriter frames records the same way into an io::AtomicFile, so the file appears whole
// at commit() or not at all.

#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "eq/io/atomic_file.hpp"

namespace eq::dataset {

class TfRecordReader {
 public:
  // Opens `path`; throws eq::Error naming it when it cannot be opened. Records longer than
  // `max_record_bytes` are refused.
  explicit TfRecordReader(const std::string& path, std::uint64_t max_record_bytes = std::uint64_t(1)
                                                                                    << 31);
  ~TfRecordReader();
  TfRecordReader(const TfRecordReader&) = delete;
  TfRecordReader& operator=(const TfRecordReader&) = delete;

  // The next record's data, or nothing at the end of the file.
  std::optional<std::string> next();
  // The index of the record next() returned last (0 for the first).
  long index() const { return m_index; }
  // "'x.tfrecord' record 3": where the last record came from, for messages.
  std::string where() const;

 private:
  std::string m_path;
  std::FILE* m_file = nullptr;
  std::uint64_t m_max_record_bytes;
  std::uint64_t m_offset = 0;
  long m_index = -1;
};

class TfRecordWriter {
 public:
  // Writes to a temporary file beside `path` (io::AtomicFile: `overwrite`, `sync`).
  TfRecordWriter(const std::string& path, bool overwrite, bool sync);
  void write(std::string_view record);
  // Renames the file into place; without commit() nothing appears under `path`.
  void commit();

 private:
  io::AtomicFile m_file;
};

// The 16 framing bytes around `data`, for tests and writers: header (12 bytes) and footer (4).
std::string tfrecord_header(std::uint64_t length);
std::string tfrecord_footer(std::string_view data);

}  // namespace eq::dataset
