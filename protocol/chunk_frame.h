#pragma once
// Binary chunk frames: the WebSocket binary messages that carry a cloud's
// samples. A frame is a fixed 72-byte header and a payload that is exactly
// one or more consecutive chunks of the .mcpc file, byte for byte
// (cloud_format.h), so a server sends file bytes as they are and a client
// decodes them with core's decodeChunk.
//
// Header (all integers little-endian):
//   offset  bytes  field
//   0       4      magic "MCVF"
//   4       2      u16 protocol version (1)
//   6       2      u16 frame type: 1 = chunks, 2 = coarse (version 3),
//                  3 = preview (version 4)
//   8       16     cloud id: the content hash, most significant byte first
//   24      8      u64 sequence number: 0, 1, 2, ... per connection
//   32      8      u64 index of the first sample
//   40      8      u64 index of the first chunk
//   48      4      u32 sample count n (the chunks' counts add up to it)
//   52      4      u32 chunk count c, 1 .. kMaxChunksPerFrame
//   56      1      u8 cloud format version (the cloud header's formatVersion)
//   57      1      u8 chunk coding: 0 = plain, 1 = set
//   58      1      u8 position encoding: 0 = unorm16, 1 = float32
//   59      1      u8 attribute count
//   60      4      u32 flags, 0 in version 1
//   64      4      u32 payload length P
//   68      4      u32 CRC-32C of bytes [0, 68) then the P payload bytes
//   72      P      payload: c whole chunks, magic to CRC each
// The chunks keep their own CRCs; the frame's CRC covers its header too,
// so a frame is checked whole before any of it is trusted. A coarse frame
// (protocol version 3) carries a residual cloud's coarse section instead,
// magic to CRC as the file holds it (core/cloud/coarse_section.h), with the
// sample and chunk fields 0; the server sends it before the first chunk.
// A preview frame (protocol version 4) is framed the same way around the
// preview of that grid (core/cloud/coarse_preview.h), a few kilobytes that
// the server sends before the coarse frame, so that a slow link shows a
// blurred coarse image at once.

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "core/cloud/cloud_header.h"
#include "protocol/cloud_id.h"
#include "protocol/limits.h"

namespace mcvr::protocol {

inline constexpr size_t kFrameHeaderBytes = 72;

/// What a frame carries; new meanings get new types (additive versions).
enum class FrameType : uint16_t {
    Chunks = 1,
    Coarse = 2,   ///< protocol version 3
    Preview = 3,  ///< protocol version 4
};

/// The smallest coarse section: magic, length and CRC around no data.
inline constexpr size_t kMinCoarseSectionBytes = 12;

/// How the payload's chunks are laid out, repeated from the cloud header so
/// that a frame of another cloud layout is refused before it is decoded.
struct ChunkLayout {
    uint8_t formatVersion = 1;
    uint8_t coding = 0;            ///< 0 = plain, 1 = set
    uint8_t positionEncoding = 0;  ///< 0 = unorm16, 1 = float32
    uint8_t attributeCount = 0;
    bool operator==(const ChunkLayout&) const = default;

    static ChunkLayout of(const CloudHeader& header);
};

/// The fields of a frame header, less the ones computed from the payload
/// (magic, version, length, CRC).
struct FrameHeader {
    FrameType type = FrameType::Chunks;
    CloudId cloud;
    uint64_t sequence = 0;
    uint64_t firstSample = 0;
    uint64_t firstChunk = 0;
    uint32_t sampleCount = 0;
    uint32_t chunkCount = 0;
    ChunkLayout layout;
    uint32_t flags = 0;
    bool operator==(const FrameHeader&) const = default;
};

/// The 72 header bytes of a frame with `payload`, CRC included: a server
/// sends them and the payload's bytes (file bytes, unchanged) as one
/// WebSocket message of two buffers, with no copy. Throws ArgumentError for
/// a payload over kMaxFramePayloadBytes.
std::array<uint8_t, kFrameHeaderBytes> encodeFrameHeader(const FrameHeader& header,
                                                         std::span<const uint8_t> payload);

/// Header and payload in one buffer.
std::vector<uint8_t> encodeFrame(const FrameHeader& header, std::span<const uint8_t> chunkBytes);

/// What a receiver accepts; every cap is checked before anything that
/// depends on the size it bounds.
struct DecodeLimits {
    uint32_t maxPayloadBytes = kDefaultFramePayloadBytes;  ///< at most kMaxFramePayloadBytes
    uint32_t maxChunks = kMaxChunksPerFrame;
};

/// A decoded frame: its header and a view of its payload inside the bytes
/// given to decodeFrame, valid while they are.
struct FrameView {
    FrameHeader header;
    std::span<const uint8_t> payload;
};

/// Validates the fixed header in the first kFrameHeaderBytes of `bytes`
/// (which may hold more) and returns it with the payload length it
/// announces: magic, version, type, flags, chunk and sample counts, and the
/// length against `limits`. It reads no payload, so a reader of a byte
/// stream can call it before it allocates for the rest. Throws ProtocolError
/// naming the field, the value found and what was expected.
FrameHeader decodeFrameHeader(std::span<const uint8_t> bytes, const DecodeLimits& limits,
                              uint32_t* payloadBytes = nullptr);

/// Validates a whole frame: `bytes` must be exactly one frame (a WebSocket
/// message). Checks the header as above, the length against the bytes
/// present and the CRC. Allocates nothing. Throws ProtocolError.
FrameView decodeFrame(std::span<const uint8_t> bytes, const DecodeLimits& limits = {});

/// One chunk of a frame's payload.
struct FrameChunk {
    uint64_t index = 0;        ///< the chunk's index in the cloud
    uint64_t firstSample = 0;  ///< the index of its first sample
    uint32_t count = 0;
    std::span<const uint8_t> bytes;  ///< magic to CRC: what decodeChunk takes
};

/// Splits a decoded frame into its chunks and checks them against the cloud
/// it claims to belong to: the cloud id and chunk layout, the first sample
/// on the first chunk's boundary, each chunk's prefix (magic, count, length:
/// core's decodeChunkPrefix) and size, the counts adding up to the frame's
/// and the chunks filling the payload exactly. The chunks' own CRCs are
/// left to decodeChunk. Throws ProtocolError naming the frame and chunk.
std::vector<FrameChunk> frameChunks(const CloudHeader& cloud, const FrameView& frame);

/// The coarse section a decoded coarse frame carries, checked against the
/// residual cloud it claims to belong to (id and chunk layout); core's
/// readCoarseSection checks the section itself. Throws ProtocolError for a
/// chunk frame, a plain cloud or another cloud.
std::span<const uint8_t> coarseSection(const CloudHeader& cloud, const FrameView& frame);

/// The preview section a decoded preview frame carries, checked as
/// coarseSection checks a coarse frame; core's decodePreviewSection checks
/// the section itself. Throws ProtocolError for any other frame, a plain
/// cloud or another cloud.
std::span<const uint8_t> previewSection(const CloudHeader& cloud, const FrameView& frame);

}  // namespace mcvr::protocol
