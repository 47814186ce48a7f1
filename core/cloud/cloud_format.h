#pragma once
// The .mcpc point-cloud format, version 1: the byte layout of a cloud file
// and of the chunks a server streams, kept in one place so that the writer,
// the reader, the server and the client cannot disagree about it.
//
// File (all integers little-endian):
//   offset   bytes  field
//   0        8      magic "MCPCLOUD"
//   8        4      u32 format version (1)
//   12       4      u32 JSON length L, at most kMaxHeaderJsonBytes
//   16       L      header JSON, UTF-8: a CloudHeader (cloud_header.h)
//   16 + L   4      u32 CRC-32C of the L JSON bytes
//   then ceil(sampleCount / chunkSamples) chunks, in generation order, and
//   nothing after the last one.
//
// Chunk (these exact bytes are also the body of a streamed chunk frame):
//   0        4      magic "CHNK"
//   4        4      u32 sample count n: header.chunkSamples, fewer in the last chunk
//   8        4      u32 payload length P, exactly chunkPayloadBytes(header, n)
//   12       P      payload
//   12 + P   4      u32 CRC-32C of bytes [4, 12 + P): count, length and payload
//
// Payload: the n positions, x y z interleaved per sample, as uint16 (unorm16,
// 6 bytes a sample) or IEEE float32 (12 bytes), then each attribute of
// header.attributes in header order, n * attributeBytes(name) bytes.
//
// Samples are in generation order, so every whole-chunk prefix of a file is
// itself a valid, unbiased cloud: a truncated file stays readable up to its
// last whole chunk.

#include <bit>
#include <cstdint>
#include <string_view>

namespace mcvr {

inline constexpr std::string_view kCloudMagic = "MCPCLOUD";
/// "CHNK" as its four bytes read as a little-endian u32.
inline constexpr uint32_t kChunkMagic = 0x4B4E4843u;
/// Cap on the header JSON, checked before allocating for it.
inline constexpr uint32_t kMaxHeaderJsonBytes = 1u << 20;
/// Cap on header.chunkSamples, so that every chunk length fits in a u32.
inline constexpr uint32_t kMaxChunkSamples = 1u << 24;

/// Magic, version and JSON length.
inline constexpr size_t kFileHeaderPrefixBytes = 16;
/// Chunk magic, sample count and payload length.
inline constexpr size_t kChunkPrefixBytes = 12;
inline constexpr size_t kCrcBytes = 4;

inline constexpr bool kLittleEndianHost = std::endian::native == std::endian::little;

inline uint32_t loadLE32(const uint8_t* p) {
    return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}

inline void storeLE32(uint8_t* p, uint32_t v) {
    p[0] = static_cast<uint8_t>(v);
    p[1] = static_cast<uint8_t>(v >> 8);
    p[2] = static_cast<uint8_t>(v >> 16);
    p[3] = static_cast<uint8_t>(v >> 24);
}

}  // namespace mcvr
