#include "protocol/chunk_frame.h"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <string>

#include "core/cloud/chunk_codec.h"
#include "core/cloud/chunk_schedule.h"
#include "core/cloud/cloud_format.h"
#include "core/cloud/coarse_preview.h"
#include "core/util/crc32c.h"
#include "core/util/error.h"
#include "protocol/json_fields.h"
#include "protocol/protocol_error.h"
#include "protocol/version.h"

namespace mcvr::protocol {
namespace {

// Field offsets of the header layout in chunk_frame.h.
constexpr size_t kMagicAt = 0, kVersionAt = 4, kTypeAt = 6, kCloudAt = 8, kSequenceAt = 24,
                 kFirstSampleAt = 32, kFirstChunkAt = 40, kSampleCountAt = 48, kChunkCountAt = 52,
                 kLayoutAt = 56, kFlagsAt = 60, kPayloadAt = 64, kCrcAt = 68;
static_assert(kCrcAt + 4 == kFrameHeaderBytes);

// The smallest chunk: its prefix and CRC around an empty payload.
constexpr size_t kMinChunkBytes = kChunkPrefixBytes + kCrcBytes;

uint16_t loadLE16(const uint8_t* p) {
    return static_cast<uint16_t>(p[0] | p[1] << 8);
}

void storeLE16(uint8_t* p, uint16_t v) {
    p[0] = static_cast<uint8_t>(v);
    p[1] = static_cast<uint8_t>(v >> 8);
}

uint64_t loadLE64(const uint8_t* p) {
    return loadLE32(p) | uint64_t(loadLE32(p + 4)) << 32;
}

void storeLE64(uint8_t* p, uint64_t v) {
    storeLE32(p, static_cast<uint32_t>(v));
    storeLE32(p + 4, static_cast<uint32_t>(v >> 32));
}

std::string hex32(uint32_t v) {
    char text[11];
    std::snprintf(text, sizeof text, "0x%08x", v);
    return text;
}

[[noreturn]] void frameError(const std::string& what, ErrorCode code = ErrorCode::BadMessage) {
    throw ProtocolError("chunk frame: " + what, code);
}

[[noreturn]] void frameError(uint64_t sequence, const std::string& what) {
    frameError(std::to_string(sequence) + ": " + what);
}

// CRC of the header's bytes before the CRC, then of the payload.
uint32_t frameCrc(std::span<const uint8_t> header, std::span<const uint8_t> payload) {
    return crc32c(payload, crc32c(header.first(kCrcAt)));
}

void checkMagicAndVersion(std::span<const uint8_t> b) {
    if (loadLE32(&b[kMagicAt]) != kFrameMagicLE)
        frameError("bad magic \"" + shownText({reinterpret_cast<const char*>(b.data()), 4}) +
                   "\", expected \"" + std::string(kFrameMagic) +
                   "\": the binary message is not an mcvr chunk frame");
    const uint16_t version = loadLE16(&b[kVersionAt]);
    if (!isSupportedVersion(version))
        frameError("protocol version " + std::to_string(version) + ", but this build speaks " +
                   supportedVersionsText());
}

FrameHeader readFields(std::span<const uint8_t> b) {
    FrameHeader h;
    h.type = static_cast<FrameType>(loadLE16(&b[kTypeAt]));
    std::copy_n(&b[kCloudAt], h.cloud.bytes.size(), h.cloud.bytes.begin());
    h.sequence = loadLE64(&b[kSequenceAt]);
    h.firstSample = loadLE64(&b[kFirstSampleAt]);
    h.firstChunk = loadLE64(&b[kFirstChunkAt]);
    h.sampleCount = loadLE32(&b[kSampleCountAt]);
    h.chunkCount = loadLE32(&b[kChunkCountAt]);
    h.layout = {b[kLayoutAt], b[kLayoutAt + 1], b[kLayoutAt + 2], b[kLayoutAt + 3]};
    h.flags = loadLE32(&b[kFlagsAt]);
    return h;
}

void checkPayloadCap(const FrameHeader& h, uint32_t payload, const DecodeLimits& limits) {
    const uint32_t maxPayload = std::min(limits.maxPayloadBytes, kMaxFramePayloadBytes);
    if (payload > maxPayload)
        throw ProtocolError("chunk frame: " + std::to_string(h.sequence) + ": payload length " +
                                std::to_string(payload) + " bytes exceeds the limit of " +
                                std::to_string(maxPayload) + " bytes",
                            ErrorCode::LimitExceeded);
}

const char* frameTypeName(FrameType type) {
    return type == FrameType::Coarse ? "coarse" : type == FrameType::Preview ? "preview" : "chunk";
}

// A coarse or preview frame names no chunk and no sample, and carries at
// least its section's framing.
void checkCoarseCounts(const FrameHeader& h, uint32_t payload, const DecodeLimits& limits) {
    const std::string type = frameTypeName(h.type);
    if (h.firstSample != 0 || h.firstChunk != 0 || h.sampleCount != 0 || h.chunkCount != 0)
        frameError(h.sequence,
                   "a " + type + " frame with sample or chunk fields set (first sample " +
                       std::to_string(h.firstSample) + ", first chunk " +
                       std::to_string(h.firstChunk) + ", " + std::to_string(h.sampleCount) +
                       " samples, " + std::to_string(h.chunkCount) + " chunks), expected all 0");
    checkPayloadCap(h, payload, limits);
    const size_t least =
        h.type == FrameType::Preview ? kMinPreviewSectionBytes : kMinCoarseSectionBytes;
    if (payload < least)
        frameError(h.sequence, "payload length " + std::to_string(payload) +
                                   " bytes is too short for a " + type + " section of at least " +
                                   std::to_string(least));
}

void checkCounts(const FrameHeader& h, uint32_t payload, const DecodeLimits& limits) {
    if (h.type != FrameType::Chunks && h.type != FrameType::Coarse && h.type != FrameType::Preview)
        frameError(h.sequence, "unknown frame type " + std::to_string(uint16_t(h.type)) +
                                   "; protocol " + supportedVersionsText() +
                                   " knows 1 (chunks), 2 (coarse) and 3 (preview): the peer "
                                   "speaks a newer protocol");
    if (h.flags != 0) frameError(h.sequence, "flags " + std::to_string(h.flags) + ", expected 0");
    if (h.type != FrameType::Chunks) return checkCoarseCounts(h, payload, limits);
    const uint32_t maxChunks = std::min(limits.maxChunks, kMaxChunksPerFrame);
    if (h.chunkCount == 0 || h.chunkCount > maxChunks)
        frameError(h.sequence, "chunk count " + std::to_string(h.chunkCount) + ", expected 1 to " +
                                   std::to_string(maxChunks));
    // Every chunk of a cloud holds at least one sample (cloud_format.h).
    if (h.sampleCount < h.chunkCount)
        frameError(h.sequence, std::to_string(h.chunkCount) + " chunks but only " +
                                   std::to_string(h.sampleCount) + " samples");
    if (h.firstSample > kMaxSamples - h.sampleCount || h.firstChunk > kMaxSamples - h.chunkCount)
        frameError(h.sequence, "first sample " + std::to_string(h.firstSample) +
                                   " or first chunk " + std::to_string(h.firstChunk) +
                                   " beyond any cloud (at most 2^48 samples)");
    checkPayloadCap(h, payload, limits);
    if (payload < uint64_t(h.chunkCount) * kMinChunkBytes)
        frameError(h.sequence, "payload length " + std::to_string(payload) + " bytes is too " +
                                   "short for " + std::to_string(h.chunkCount) +
                                   " chunks of at least 16 bytes each");
}

[[noreturn]] void chunkError(const FrameHeader& h, uint64_t chunk, const std::string& what) {
    frameError(h.sequence, "chunk " + std::to_string(chunk) + ": " + what);
}

void checkCloudIdentity(const CloudHeader& cloud, const FrameHeader& h) {
    const std::string id = cloud.contentHash();
    if (h.cloud.hex() != id)
        frameError(h.sequence, "cloud id " + h.cloud.hex() + ", but the stream's cloud is " + id);
    if (!(h.layout == ChunkLayout::of(cloud)))
        frameError(h.sequence, "chunk layout (format " + std::to_string(h.layout.formatVersion) +
                                   ", coding " + std::to_string(h.layout.coding) + ", positions " +
                                   std::to_string(h.layout.positionEncoding) + ", " +
                                   std::to_string(h.layout.attributeCount) +
                                   " attributes) is not the cloud header's");
}

void checkCloud(const CloudHeader& cloud, const FrameHeader& h) {
    if (h.type != FrameType::Chunks)
        frameError(h.sequence,
                   "a " + std::string(frameTypeName(h.type)) + " frame where chunks were expected");
    checkCloudIdentity(cloud, h);
    const uint64_t chunks = chunkCount(cloud);
    if (h.firstChunk > chunks || h.chunkCount > chunks - h.firstChunk)
        frameError(h.sequence, "chunks [" + std::to_string(h.firstChunk) + ", " +
                                   std::to_string(h.firstChunk + h.chunkCount) +
                                   ") beyond the cloud's " + std::to_string(chunks));
    const uint64_t first = firstSampleOfChunk(cloud, h.firstChunk);
    if (h.firstSample != first)
        frameError(h.sequence, "first sample " + std::to_string(h.firstSample) +
                                   " is not the first of chunk " + std::to_string(h.firstChunk) +
                                   " (" + std::to_string(first) + ")");
}

}  // namespace

ChunkLayout ChunkLayout::of(const CloudHeader& header) {
    ChunkLayout l;
    l.formatVersion = static_cast<uint8_t>(header.formatVersion);
    switch (header.chunkCoding) {
        case ChunkCoding::Plain:
            l.coding = 0;
            break;
        case ChunkCoding::Set:
            l.coding = 1;
            break;
    }
    switch (header.positions) {
        case PositionEncoding::UNorm16:
            l.positionEncoding = 0;
            break;
        case PositionEncoding::Float32:
            l.positionEncoding = 1;
            break;
    }
    l.attributeCount = static_cast<uint8_t>(header.attributes.size());
    return l;
}

std::array<uint8_t, kFrameHeaderBytes> encodeFrameHeader(const FrameHeader& h,
                                                         std::span<const uint8_t> payload) {
    if (payload.size() > kMaxFramePayloadBytes)
        throw ArgumentError("cannot frame " + std::to_string(payload.size()) +
                            " payload bytes: a frame holds at most " +
                            std::to_string(kMaxFramePayloadBytes) + "; send fewer chunks");
    std::array<uint8_t, kFrameHeaderBytes> b{};
    storeLE32(&b[kMagicAt], kFrameMagicLE);
    storeLE16(&b[kVersionAt], static_cast<uint16_t>(kFrameVersion));
    storeLE16(&b[kTypeAt], static_cast<uint16_t>(h.type));
    std::copy(h.cloud.bytes.begin(), h.cloud.bytes.end(), &b[kCloudAt]);
    storeLE64(&b[kSequenceAt], h.sequence);
    storeLE64(&b[kFirstSampleAt], h.firstSample);
    storeLE64(&b[kFirstChunkAt], h.firstChunk);
    storeLE32(&b[kSampleCountAt], h.sampleCount);
    storeLE32(&b[kChunkCountAt], h.chunkCount);
    b[kLayoutAt] = h.layout.formatVersion;
    b[kLayoutAt + 1] = h.layout.coding;
    b[kLayoutAt + 2] = h.layout.positionEncoding;
    b[kLayoutAt + 3] = h.layout.attributeCount;
    storeLE32(&b[kFlagsAt], h.flags);
    storeLE32(&b[kPayloadAt], static_cast<uint32_t>(payload.size()));
    storeLE32(&b[kCrcAt], frameCrc(b, payload));
    return b;
}

std::vector<uint8_t> encodeFrame(const FrameHeader& header, std::span<const uint8_t> chunkBytes) {
    const auto head = encodeFrameHeader(header, chunkBytes);
    std::vector<uint8_t> out(head.size() + chunkBytes.size());
    std::copy(head.begin(), head.end(), out.begin());
    if (!chunkBytes.empty())
        std::memcpy(out.data() + head.size(), chunkBytes.data(), chunkBytes.size());
    return out;
}

FrameHeader decodeFrameHeader(std::span<const uint8_t> bytes, const DecodeLimits& limits,
                              uint32_t* payloadBytes) {
    if (bytes.size() < kFrameHeaderBytes)
        frameError("only " + std::to_string(bytes.size()) + " bytes; a frame header is " +
                   std::to_string(kFrameHeaderBytes));
    checkMagicAndVersion(bytes);
    const FrameHeader h = readFields(bytes);
    const uint32_t payload = loadLE32(&bytes[kPayloadAt]);
    checkCounts(h, payload, limits);
    if (payloadBytes) *payloadBytes = payload;
    return h;
}

FrameView decodeFrame(std::span<const uint8_t> bytes, const DecodeLimits& limits) {
    uint32_t payload = 0;
    const FrameHeader h = decodeFrameHeader(bytes, limits, &payload);
    const size_t expected = kFrameHeaderBytes + size_t(payload);
    if (bytes.size() != expected)
        frameError(h.sequence, std::to_string(bytes.size()) + " bytes, but its header announces " +
                                   std::to_string(expected) +
                                   (bytes.size() < expected ? ": the frame is truncated"
                                                            : ": bytes follow the payload"));
    const auto body = bytes.subspan(kFrameHeaderBytes);
    const uint32_t stored = loadLE32(&bytes[kCrcAt]);
    const uint32_t computed = frameCrc(bytes, body);
    if (stored != computed)
        frameError(h.sequence, "CRC32C mismatch (stored " + hex32(stored) + ", computed " +
                                   hex32(computed) + "): the frame is corrupted");
    return {h, body};
}

std::vector<FrameChunk> frameChunks(const CloudHeader& cloud, const FrameView& frame) {
    const FrameHeader& h = frame.header;
    checkCloud(cloud, h);
    std::vector<FrameChunk> chunks;
    chunks.reserve(h.chunkCount);  // bounded by DecodeLimits::maxChunks and by the payload
    std::span<const uint8_t> rest = frame.payload;
    uint64_t sample = h.firstSample;
    for (uint64_t c = h.firstChunk; c < h.firstChunk + h.chunkCount; ++c) {
        ChunkPrefix prefix;
        try {
            prefix = decodeChunkPrefix(cloud, rest, c);
        } catch (const CloudError& e) {
            frameError(h.sequence, e.what());
        }
        if (prefix.count != chunkSampleCount(cloud, c))
            chunkError(h, c,
                       "holds " + std::to_string(prefix.count) + " samples, but the " +
                           "cloud's chunk holds " + std::to_string(chunkSampleCount(cloud, c)));
        const size_t size = kChunkPrefixBytes + size_t(prefix.payloadBytes) + kCrcBytes;
        if (size > rest.size())
            chunkError(h, c,
                       std::to_string(size) + " bytes, but the payload has only " +
                           std::to_string(rest.size()) + " left");
        chunks.push_back({c, sample, prefix.count, rest.first(size)});
        sample += prefix.count;
        rest = rest.subspan(size);
    }
    if (!rest.empty())
        frameError(h.sequence, std::to_string(rest.size()) + " payload bytes after its " +
                                   std::to_string(h.chunkCount) + " chunks");
    if (sample - h.firstSample != h.sampleCount)
        frameError(h.sequence, "its chunks hold " + std::to_string(sample - h.firstSample) +
                                   " samples, but its header says " +
                                   std::to_string(h.sampleCount));
    return chunks;
}

namespace {

std::span<const uint8_t> sectionOf(const CloudHeader& cloud, const FrameView& frame,
                                   FrameType type) {
    const FrameHeader& h = frame.header;
    const std::string name = frameTypeName(type);
    const std::string found = h.type == FrameType::Chunks
                                  ? std::string("chunks")
                                  : "a " + std::string(frameTypeName(h.type)) + " frame";
    if (h.type != type)
        frameError(h.sequence,
                   found + " where the " + name + " frame of a residual cloud was expected");
    if (!cloud.residual)
        frameError(h.sequence,
                   "a " + name + " frame on the stream of a plain cloud, which has none");
    checkCloudIdentity(cloud, h);
    return frame.payload;
}

}  // namespace

std::span<const uint8_t> coarseSection(const CloudHeader& cloud, const FrameView& frame) {
    return sectionOf(cloud, frame, FrameType::Coarse);
}

std::span<const uint8_t> previewSection(const CloudHeader& cloud, const FrameView& frame) {
    return sectionOf(cloud, frame, FrameType::Preview);
}

}  // namespace mcvr::protocol
