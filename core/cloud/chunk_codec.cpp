#include "core/cloud/chunk_codec.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <type_traits>

#include "core/cloud/cloud_format.h"
#include "core/cloud/sample_attribute.h"
#include "core/cloud/set_chunk.h"
#include "core/sampling/counter_rng.h"
#include "core/util/crc32c.h"
#include "core/util/error.h"

namespace mcvr {
namespace {

[[noreturn]] void chunkError(uint64_t index, const std::string& what) {
    throw CloudError("chunk " + std::to_string(index) + ": " + what);
}

std::string hex32(uint32_t v) {
    char text[11];
    std::snprintf(text, sizeof text, "0x%08x", v);
    return text;
}

// The four bytes of a magic, printable characters as they are, others as '.'.
std::string printable(const uint8_t* p, size_t n) {
    std::string s;
    for (size_t i = 0; i < n; ++i) s += (p[i] >= 0x20 && p[i] < 0x7f) ? char(p[i]) : '.';
    return s;
}

template <typename T>
using Bits = std::conditional_t<sizeof(T) == 2, uint16_t, uint32_t>;

// Little-endian hosts copy the payload as it is; others swap every value.
template <typename T>
void storeLE(uint8_t* dst, std::span<const T> src) {
    if (src.empty()) return;
    if constexpr (kLittleEndianHost) {
        std::memcpy(dst, src.data(), src.size_bytes());
    } else {
        for (size_t i = 0; i < src.size(); ++i) {
            Bits<T> u;
            std::memcpy(&u, &src[i], sizeof u);
            for (size_t b = 0; b < sizeof u; ++b) dst[i * sizeof u + b] = uint8_t(u >> (8 * b));
        }
    }
}

template <typename T>
void loadLE(std::span<T> dst, const uint8_t* src) {
    if (dst.empty()) return;
    if constexpr (kLittleEndianHost) {
        std::memcpy(dst.data(), src, dst.size_bytes());
    } else {
        for (size_t i = 0; i < dst.size(); ++i) {
            Bits<T> u = 0;
            for (size_t b = 0; b < sizeof u; ++b) u |= Bits<T>(src[i * sizeof u + b]) << (8 * b);
            std::memcpy(&dst[i], &u, sizeof u);
        }
    }
}

void checkLayout(const CloudHeader& header, const PointCloud& cloud) {
    if (cloud.header().positions != header.positions ||
        cloud.header().attributes != header.attributes)
        throw ArgumentError("cannot encode a chunk: the cloud stores " +
                            encodingName(cloud.header().positions) + " positions and " +
                            std::to_string(cloud.attributeCount()) +
                            " attributes, which is not the layout the header describes");
    // header() is mutable, so a caller may have changed sampleCount without resize().
    const size_t stored = cloud.unorm16().size() + cloud.float32().size();
    if (stored != 3 * cloud.size())
        throw ArgumentError("cannot encode a chunk: the cloud stores " +
                            std::to_string(stored / 3) + " positions but its header says " +
                            std::to_string(cloud.size()) +
                            " samples; change the size with PointCloud::resize()");
}

void appendPlainPayload(const CloudHeader& header, const PointCloud& cloud, uint64_t firstSample,
                        uint32_t count, std::vector<uint8_t>& out) {
    const size_t start = out.size();
    out.resize(start + chunkPayloadBytes(header, count));
    uint8_t* p = out.data() + start;
    const size_t first = static_cast<size_t>(firstSample);
    if (header.positions == PositionEncoding::UNorm16)
        storeLE(p, cloud.unorm16().subspan(3 * first, 3 * size_t(count)));
    else
        storeLE(p, cloud.float32().subspan(3 * first, 3 * size_t(count)));
    p += size_t(positionBytes(header.positions)) * count;
    for (size_t a = 0; a < cloud.attributeCount(); ++a) {
        const size_t stride = static_cast<size_t>(cloud.attributeStride(a));
        const auto bytes = cloud.attribute(a).subspan(first * stride, size_t(count) * stride);
        if (!bytes.empty()) std::memcpy(p, bytes.data(), bytes.size());
        p += bytes.size();
    }
    assert(p == out.data() + out.size());
}

void decodePlainPayload(const CloudHeader& header, std::span<const uint8_t> payload, uint32_t count,
                        uint64_t chunkIndex, DecodedChunk& chunk) {
    const size_t n = count;
    const uint8_t* p = payload.data();
    if (header.positions == PositionEncoding::UNorm16) {
        chunk.float32.clear();
        chunk.unorm16.resize(3 * n);
        loadLE(std::span(chunk.unorm16), p);
    } else {
        chunk.unorm16.clear();
        chunk.float32.resize(3 * n);
        loadLE(std::span(chunk.float32), p);
        for (size_t i = 0; i < chunk.float32.size(); ++i)
            if (!std::isfinite(chunk.float32[i]))
                chunkError(chunkIndex, "sample " + std::to_string(i / 3) +
                                           " has a non-finite float32 coordinate");
    }
    p += size_t(positionBytes(header.positions)) * n;
    chunk.attributes.resize(header.attributes.size());
    for (size_t a = 0; a < header.attributes.size(); ++a) {
        const size_t bytesOf = n * static_cast<size_t>(attributeBytes(header.attributes[a]));
        chunk.attributes[a].assign(p, p + bytesOf);
        p += bytesOf;
    }
    assert(p == payload.data() + payload.size());
}

}  // namespace

size_t sampleBytes(const CloudHeader& header) {
    size_t bytes = static_cast<size_t>(positionBytes(header.positions));
    for (const auto& name : header.attributes) bytes += static_cast<size_t>(attributeBytes(name));
    return bytes;
}

size_t chunkPayloadBytes(const CloudHeader& header, uint32_t count) {
    return sampleBytes(header) * count;
}

size_t chunkBytes(const CloudHeader& header, uint32_t count) {
    return kChunkPrefixBytes + chunkPayloadBytes(header, count) + kCrcBytes;
}

size_t maxChunkPayloadBytes(const CloudHeader& header, uint32_t count) {
    return header.chunkCoding == ChunkCoding::Set ? maxSetPayloadBytes(header, count)
                                                  : chunkPayloadBytes(header, count);
}

std::vector<uint8_t> encodeChunk(const CloudHeader& header, const PointCloud& cloud,
                                 uint64_t firstSample, uint32_t count) {
    checkLayout(header, cloud);
    if (count > header.chunkSamples)
        throw ArgumentError("cannot encode a chunk of " + std::to_string(count) +
                            " samples: the header allows at most " +
                            std::to_string(header.chunkSamples) + " per chunk");
    if (firstSample > cloud.size() || count > cloud.size() - firstSample)
        throw ArgumentError("cannot encode samples [" + std::to_string(firstSample) + ", " +
                            std::to_string(firstSample + count) + "): the cloud holds " +
                            std::to_string(cloud.size()));
    std::vector<uint8_t> out(kChunkPrefixBytes);
    storeLE32(&out[0], kChunkMagic);
    storeLE32(&out[4], count);
    if (header.chunkCoding == ChunkCoding::Set)
        encodeSetPayload(header, PositionGrid(header), cloud, firstSample, count, out);
    else
        appendPlainPayload(header, cloud, firstSample, count, out);
    const size_t payload = out.size() - kChunkPrefixBytes;
    assert(payload <= maxChunkPayloadBytes(header, count));
    storeLE32(&out[8], static_cast<uint32_t>(payload));
    out.resize(out.size() + kCrcBytes);
    storeLE32(&out[kChunkPrefixBytes + payload], crc32c(std::span(out).subspan(4, 8 + payload)));
    return out;
}

PositionBlock DecodedChunk::positions() const {
    PositionBlock b;
    b.encoding = encoding;
    b.unorm16 = unorm16.empty() ? nullptr : unorm16.data();
    b.float32 = float32.empty() ? nullptr : float32.data();
    b.count = count;
    return b;
}

ChunkPrefix decodeChunkPrefix(const CloudHeader& header, std::span<const uint8_t> bytes,
                              uint64_t chunkIndex) {
    if (bytes.size() < kChunkPrefixBytes)
        chunkError(chunkIndex, "only " + std::to_string(bytes.size()) +
                                   " bytes; a chunk starts with a 12-byte prefix");
    const uint32_t magic = loadLE32(bytes.data());
    if (magic != kChunkMagic)
        chunkError(chunkIndex, "bad chunk magic " + hex32(magic) + " (\"" +
                                   printable(bytes.data(), 4) +
                                   "\", expected \"CHNK\"): the data is corrupted");
    ChunkPrefix prefix;
    prefix.count = loadLE32(bytes.data() + 4);
    prefix.payloadBytes = loadLE32(bytes.data() + 8);
    if (prefix.count > header.chunkSamples)
        chunkError(chunkIndex, "holds " + std::to_string(prefix.count) +
                                   " samples but the header allows at most " +
                                   std::to_string(header.chunkSamples) +
                                   " per chunk: the data is corrupted");
    if (header.chunkCoding == ChunkCoding::Set) {
        const size_t lo = minSetPayloadBytes(header, prefix.count);
        const size_t hi = maxSetPayloadBytes(header, prefix.count);
        if (prefix.payloadBytes < lo || prefix.payloadBytes > hi)
            chunkError(chunkIndex, "payload length " + std::to_string(prefix.payloadBytes) +
                                       " bytes, but a set-coded chunk of " +
                                       std::to_string(prefix.count) + " samples takes " +
                                       std::to_string(lo) + " to " + std::to_string(hi) +
                                       ": the data is corrupted");
        return prefix;
    }
    const size_t expected = chunkPayloadBytes(header, prefix.count);
    if (prefix.payloadBytes != expected)
        chunkError(chunkIndex, "payload length " + std::to_string(prefix.payloadBytes) +
                                   " bytes, but " + std::to_string(prefix.count) + " samples of " +
                                   std::to_string(sampleBytes(header)) + " bytes take " +
                                   std::to_string(expected) + ": the data is corrupted");
    return prefix;
}

DecodedChunk decodeChunk(const CloudHeader& header, std::span<const uint8_t> bytes,
                         uint64_t chunkIndex) {
    DecodedChunk chunk;
    ChunkDecoder(header).decode(bytes, chunkIndex, chunk);
    return chunk;
}

ChunkDecoder::ChunkDecoder(const CloudHeader& header) : header_(header) {
    if (header_.chunkCoding == ChunkCoding::Set) grid_.emplace(header_);
}

std::span<const uint8_t> ChunkDecoder::checkedPayload(std::span<const uint8_t> bytes,
                                                      uint64_t chunkIndex,
                                                      ChunkPrefix& prefix) const {
    prefix = decodeChunkPrefix(header_, bytes, chunkIndex);
    const size_t total = kChunkPrefixBytes + prefix.payloadBytes + kCrcBytes;
    if (bytes.size() != total)
        chunkError(chunkIndex, std::to_string(bytes.size()) + " bytes given, but a chunk of " +
                                   std::to_string(prefix.count) + " samples with a " +
                                   std::to_string(prefix.payloadBytes) + "-byte payload is " +
                                   std::to_string(total) + " bytes");
    const uint32_t stored = loadLE32(bytes.data() + total - kCrcBytes);
    const uint32_t computed = crc32c(bytes.subspan(4, 8 + size_t(prefix.payloadBytes)));
    if (stored != computed)
        chunkError(chunkIndex, "CRC32C mismatch (stored " + hex32(stored) + ", computed " +
                                   hex32(computed) + "): the chunk is corrupted");
    return bytes.subspan(kChunkPrefixBytes, prefix.payloadBytes);
}

void ChunkDecoder::decode(std::span<const uint8_t> bytes, uint64_t chunkIndex,
                          DecodedChunk& out) const {
    ChunkPrefix prefix;
    const auto payload = checkedPayload(bytes, chunkIndex, prefix);
    out.count = prefix.count;
    out.encoding = header_.positions;
    if (!grid_) return decodePlainPayload(header_, payload, prefix.count, chunkIndex, out);
    try {
        decodeSetPayload(header_, *grid_, payload, prefix.count, chunkIndex, out);
    } catch (const CloudError& e) {
        chunkError(chunkIndex, std::string(e.what()) + ": the chunk is corrupted");
    }
}

void ChunkDecoder::visitPositions(std::span<const uint8_t> bytes, uint64_t chunkIndex,
                                  const std::function<void(const PositionBlock&)>& visit) const {
    if (!grid_) {
        DecodedChunk chunk;
        decode(bytes, chunkIndex, chunk);
        visit(chunk.positions());
        return;
    }
    ChunkPrefix prefix;
    const auto payload = checkedPayload(bytes, chunkIndex, prefix);
    try {
        visitSetPositions(payload, prefix.count, chunkIndex, visit);
    } catch (const CloudError& e) {
        chunkError(chunkIndex, std::string(e.what()) + ": the chunk is corrupted");
    }
}

void ChunkDecoder::visitSetPositions(std::span<const uint8_t> payload, uint32_t count,
                                     uint64_t chunkIndex,
                                     const std::function<void(const PositionBlock&)>& visit) const {
    SetPositionReader reader(header_, *grid_, payload, count, chunkIndex);
    PositionBlock block;
    block.encoding = header_.positions;
    if (header_.positions == PositionEncoding::UNorm16) {
        uint16_t batch[3 * kPositionBatch];
        block.unorm16 = batch;
        while ((block.count = reader.read(batch, kPositionBatch)) > 0) visit(block);
    } else {
        float batch[3 * kPositionBatch];
        block.float32 = batch;
        while ((block.count = reader.read(batch, kPositionBatch)) > 0) visit(block);
    }
    reader.finish();
}

void shuffleChunk(const CloudHeader& header, uint64_t chunkIndex, DecodedChunk& chunk,
                  uint32_t count) {
    if (count > chunk.count)
        throw ArgumentError("cannot put " + std::to_string(count) +
                            " samples first in a chunk of " + std::to_string(chunk.count));
    const CounterRng rng(header.seed ^ kPrefixOrderKey);
    const uint64_t first = firstSampleOfChunk(header, chunkIndex);
    const uint64_t n = chunk.count;
    std::vector<size_t> strides;
    for (const auto& name : header.attributes) strides.push_back(size_t(attributeBytes(name)));
    for (uint64_t i = 0; i < count && i + 1 < n; ++i) {
        __extension__ typedef unsigned __int128 Wide;
        const uint64_t j = i + uint64_t((Wide(rng.bits(first + i, 0)) * (n - i)) >> 64);
        if (j == i) continue;
        if (chunk.encoding == PositionEncoding::UNorm16)
            std::swap_ranges(&chunk.unorm16[3 * i], &chunk.unorm16[3 * i] + 3,
                             &chunk.unorm16[3 * j]);
        else
            std::swap_ranges(&chunk.float32[3 * i], &chunk.float32[3 * i] + 3,
                             &chunk.float32[3 * j]);
        for (size_t a = 0; a < strides.size(); ++a) {
            uint8_t* bytes = chunk.attributes[a].data();
            std::swap_ranges(bytes + strides[a] * i, bytes + strides[a] * (i + 1),
                             bytes + strides[a] * j);
        }
    }
}

}  // namespace mcvr
