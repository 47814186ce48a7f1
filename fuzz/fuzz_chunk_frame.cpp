// Fuzz target: a binary chunk frame (protocol/chunk_frame.h) as a stream
// client decodes it: the frame, its chunks against the cloud, each chunk.
// The first byte picks the cloud (fuzz_clouds.h); the rest is the frame, into
// which the target writes that cloud's id and the frame's CRC, and each
// chunk gets its CRC too, so that the fuzzer reaches what lies behind them.

#include <cstdint>
#include <span>
#include <vector>

#include "core/cloud/chunk_codec.h"
#include "core/util/crc32c.h"
#include "core/util/error.h"
#include "fuzz/fuzz_clouds.h"
#include "protocol/chunk_frame.h"

namespace {

using namespace mcvr;

void fixFrame(std::vector<uint8_t>& frame, const CloudHeader& header) {
    if (frame.size() < protocol::kFrameHeaderBytes) return;
    const protocol::CloudId id = protocol::CloudId::fromHex(header.contentHash());
    std::copy(id.bytes.begin(), id.bytes.end(), frame.begin() + 8);
    const uint32_t head = crc32c(std::span(frame).first(68));
    const uint32_t crc = crc32c(std::span(frame).subspan(protocol::kFrameHeaderBytes), head);
    storeLE32(frame.data() + 68, crc);
}

void decodeFrameChunks(const CloudHeader& header, std::span<const uint8_t> bytes) {
    const protocol::FrameView frame = protocol::decodeFrame(bytes);
    const ChunkDecoder decoder(header);
    DecodedChunk chunk;
    for (const protocol::FrameChunk& c : protocol::frameChunks(header, frame)) {
        const auto body = c.bytes.first(c.bytes.size() - kCrcBytes);
        decoder.decode(fuzz::withChunkCrc(body), c.index, chunk);
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size < 1) return 0;
    const CloudHeader header = fuzz::fuzzHeader(data[0] & 15);
    std::vector<uint8_t> frame(data + 1, data + size);
    fixFrame(frame, header);
    try {
        decodeFrameChunks(header, frame);
    } catch (const Error&) {
    }
    return 0;
}
