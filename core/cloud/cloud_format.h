#pragma once
// The .mcpc point-cloud format, versions 1 to 3: the byte layout of a
// cloud file and of the chunks a server streams, kept in one place so that
// the writer, the reader, the server and the client cannot disagree about it.
//
// File (all integers little-endian):
//   offset   bytes  field
//   0        8      magic "MCPCLOUD"
//   8        4      u32 format version (1 to 3, as the JSON's formatVersion)
//   12       4      u32 JSON length L, at most kMaxHeaderJsonBytes
//   16       L      header JSON, UTF-8: a CloudHeader (cloud_header.h)
//   16 + L   4      u32 CRC-32C of the L JSON bytes
//   version 3 (a residual cloud, residual_fields.h) only: the coarse grid
//   section of coarse_section.h
//   then chunkCount(header) chunks (chunk_schedule.h), in generation order,
//   and nothing after the last one; a residual cloud's chunks each hold
//   samples of the sign residualChunkSigns gives them.
//
// Chunk (these exact bytes are also the body of a streamed chunk frame):
//   0        4      magic "CHNK"
//   4        4      u32 sample count n: chunkSampleCount(header, index)
//   8        4      u32 payload length P
//   12       P      payload
//   12 + P   4      u32 CRC-32C of bytes [4, 12 + P): count, length and payload
//
// Plain payload (chunkCoding "plain", every version-1 chunk), P exactly
// chunkPayloadBytes(header, n): the n positions, x y z interleaved per
// sample, as uint16 (unorm16, 6 bytes a sample) or IEEE float32 (12 bytes),
// then each attribute of header.attributes in header order, n *
// attributeBytes(name) bytes. Samples are in generation order.
//
// Set payload (chunkCoding "set", version 2), P within
// [minSetPayloadBytes, maxSetPayloadBytes] (set_chunk.h):
//   0        4      u32 S: bytes of the position stream
//   4        S      the gaps between consecutive Morton codes of the samples'
//                   cells (position_grid.h), sorted, the first from 0, as
//                   adaptive Rice codes (gap_coder.h)
//   4 + S           each attribute of header.attributes, in the same order
// The i-th sample in curve order decodes at its cell (position_grid.h) with
// the jitter of slot g = the chunk's first sample index + i (CellJitter in
// set_chunk.h).
//
// Order within a set-coded chunk carries no information, so a consumer that
// needs an order (a prefix that ends inside the chunk, an in-memory cloud
// whose every prefix must be unbiased) applies forward Fisher-Yates to the
// curve order: for i = 0, 1, ...: swap i with i + floor(u (n - i) / 2^64),
// u = CounterRng(header.seed ^ kPrefixOrderKey).bits(g, 0), g as above. The
// first m samples are then a uniformly random m-subset of the chunk, the
// same one for every reader.
//
// Whole chunks are in generation order, so every whole-chunk prefix of a
// file is itself a valid, unbiased cloud: a truncated file stays readable
// up to its last whole chunk.

#include <bit>
#include <cstdint>
#include <string_view>

namespace mcvr {

inline constexpr std::string_view kCloudMagic = "MCPCLOUD";
/// "CHNK" as its four bytes read as a little-endian u32.
inline constexpr uint32_t kChunkMagic = 0x4B4E4843u;
/// Cap on the header JSON, checked before allocating for it.
inline constexpr uint32_t kMaxHeaderJsonBytes = 1u << 20;
/// Cap on how deeply the header JSON nests: its own fields are two levels
/// deep, and the cap leaves extra fields room while a stream message that
/// carries the header stays within the protocol's own cap.
inline constexpr int kMaxHeaderJsonDepth = 16;
/// Cap on header.chunkSamples, so that every chunk length fits in a u32.
inline constexpr uint32_t kMaxChunkSamples = 1u << 24;

/// Seed offsets of the two counter-based streams of set-coded chunks.
inline constexpr uint64_t kCellJitterKey = 0x6a69747465723235ull;
inline constexpr uint64_t kPrefixOrderKey = 0x7072656669783235ull;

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
