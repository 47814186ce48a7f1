#pragma once
// CRC-32C (Castagnoli): the checksum of every header and chunk of a point
// cloud, on disk and on the wire. It is the CRC that x86 computes in hardware
// (SSE4.2), so checking a chunk costs far less than reading it.

#include <cstdint>
#include <span>

namespace mcvr {

/// CRC-32C of `data` (reflected polynomial 0x82F63B78, initial value and
/// final xor 0xFFFFFFFF): crc32c("123456789") == 0xE3069283. `seed` is the
/// CRC of the bytes before `data`, so crc32c(b, crc32c(a)) == crc32c(a + b).
/// Uses the SSE4.2 instruction when the CPU has it, and folds inputs of 256
/// bytes and more by carry-less multiplication where AVX-512 VPCLMULQDQ is.
uint32_t crc32c(std::span<const uint8_t> data, uint32_t seed = 0);

/// The table-driven (slice-by-8) implementation, on any CPU.
uint32_t crc32cPortable(std::span<const uint8_t> data, uint32_t seed = 0);

/// Whether this CPU and build can run crc32cHardware().
bool crc32cHardwareAvailable();
/// The SSE4.2 implementation (folding long inputs where it can); call only
/// when crc32cHardwareAvailable().
uint32_t crc32cHardware(std::span<const uint8_t> data, uint32_t seed = 0);

}  // namespace mcvr
