#pragma once
// CRC-32C (Castagnoli, reflected polynomial 0x82F63B78, initial value and final xor 0xFFFFFFFF)
// and the masking TFRecord files store it with (tensorflow's tsl/lib/hash/crc32c.h).
//
// Debian 12 packages no maintained C or C++ CRC-32C library (only python3-crc32c), so this is
// our own: the SSE4.2 crc32 instruction (which computes CRC-32C) 8 bytes at a time where the
// CPU has it (checked at run time; the byte table took 12 % of an RLDS run), else
// the table-driven form sliced by 8 bytes. Check value: crc32c("123456789") = 0xE3069283.
//
// A CRC stored inside data that is itself checksummed is masked, so that the CRC of a string
// holding CRCs does not degenerate: mask(c) = rotate_right(c, 15) + 0xa282ead8 (mod 2^32), and
// unmask() is its inverse.

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace eq::dataset {

// The CRC-32C of `crc`'s data followed by `data` (crc32c_extend(0, d) = crc32c(d)).
std::uint32_t crc32c_extend(std::uint32_t crc, std::string_view data);
// The table-driven form alone, whatever the CPU (for tests: it must equal crc32c_extend()).
std::uint32_t crc32c_extend_portable(std::uint32_t crc, std::string_view data);
// Whether crc32c_extend() uses the CPU's crc32 instruction here.
bool crc32c_is_hardware();
inline std::uint32_t crc32c(std::string_view data) {
  return crc32c_extend(0, data);
}

constexpr std::uint32_t kCrcMaskDelta = 0xa282ead8u;
constexpr std::uint32_t mask_crc(std::uint32_t crc) {
  return ((crc >> 15) | (crc << 17)) + kCrcMaskDelta;
}
constexpr std::uint32_t unmask_crc(std::uint32_t masked) {
  const std::uint32_t rotated = masked - kCrcMaskDelta;
  return (rotated >> 17) | (rotated << 15);
}

}  // namespace eq::dataset
