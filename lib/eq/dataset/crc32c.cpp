#include "eq/dataset/crc32c.hpp"

#include <array>
#include <cstring>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <nmmintrin.h>
#define EQ_CRC32C_SSE42 1
#endif

namespace eq::dataset {
namespace {

constexpr std::uint32_t kCrc32cPolynomial = 0x82F63B78u;  // 0x1EDC6F41 bit-reversed

// Slicing-by-8 tables: crc32c_tables[0] is the byte table; table[k][i] is the CRC of byte i
// followed by k zero bytes.
using Crc32cTables = std::array<std::array<std::uint32_t, 256>, 8>;

constexpr Crc32cTables make_crc32c_tables() {
  Crc32cTables tables{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t value = i;
    for (int bit = 0; bit < 8; ++bit)
      value = (value & 1u) ? (value >> 1) ^ kCrc32cPolynomial : value >> 1;
    tables[0][i] = value;
  }
  for (std::size_t k = 1; k < 8; ++k) {
    for (std::size_t i = 0; i < 256; ++i) {
      const std::uint32_t previous = tables[k - 1][i];
      tables[k][i] = (previous >> 8) ^ tables[0][previous & 0xFFu];
    }
  }
  return tables;
}

constexpr Crc32cTables kCrc32cTables = make_crc32c_tables();

std::uint64_t crc32c_load_le64(const unsigned char* p) {
  std::uint64_t value = 0;
  for (int i = 7; i >= 0; --i)
    value = (value << 8) | p[i];
  return value;
}

#ifdef EQ_CRC32C_SSE42
__attribute__((target("sse4.2"))) std::uint32_t crc32c_sse42(std::uint32_t crc,
                                                             const unsigned char* p,
                                                             std::size_t n) {
  std::uint64_t value = ~crc;
  for (; n >= 8; n -= 8, p += 8) {
    std::uint64_t word;
    std::memcpy(&word, p, sizeof word);  // x86 is little-endian
    value = _mm_crc32_u64(value, word);
  }
  auto narrow = static_cast<std::uint32_t>(value);
  for (; n > 0; --n, ++p)
    narrow = _mm_crc32_u8(narrow, *p);
  return ~narrow;
}

bool crc32c_has_sse42() {
  static const bool has = __builtin_cpu_supports("sse4.2");
  return has;
}
#endif

}  // namespace

std::uint32_t crc32c_extend_portable(std::uint32_t crc, std::string_view data) {
  const auto* p = reinterpret_cast<const unsigned char*>(data.data());
  std::size_t n = data.size();
  std::uint32_t value = ~crc;
  const auto& t = kCrc32cTables;
  for (; n >= 8; n -= 8, p += 8) {
    const std::uint64_t word = crc32c_load_le64(p) ^ value;
    value = t[7][word & 0xFFu] ^ t[6][(word >> 8) & 0xFFu] ^ t[5][(word >> 16) & 0xFFu] ^
            t[4][(word >> 24) & 0xFFu] ^ t[3][(word >> 32) & 0xFFu] ^ t[2][(word >> 40) & 0xFFu] ^
            t[1][(word >> 48) & 0xFFu] ^ t[0][word >> 56];
  }
  for (; n > 0; --n, ++p)
    value = t[0][(value ^ *p) & 0xFFu] ^ (value >> 8);
  return ~value;
}

bool crc32c_is_hardware() {
#ifdef EQ_CRC32C_SSE42
  return crc32c_has_sse42();
#else
  return false;
#endif
}

std::uint32_t crc32c_extend(std::uint32_t crc, std::string_view data) {
#ifdef EQ_CRC32C_SSE42
  if (crc32c_has_sse42())
    return crc32c_sse42(crc, reinterpret_cast<const unsigned char*>(data.data()), data.size());
#endif
  return crc32c_extend_portable(crc, data);
}

}  // namespace eq::dataset
