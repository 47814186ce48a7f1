// Binary chunk frames: the documented byte layout, round trips, and every
// way a frame can arrive broken: truncated at any byte, oversized lengths,
// flipped bits, unknown types, frames of another cloud.

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "core/cloud/cloud_format.h"
#include "core/util/crc32c.h"
#include "tests/protocol/protocol_fixtures.h"

namespace mcvr::protocol {
namespace {

using test::expectProtocolError;
using test::makeFrame;

// Rewrites the frame's CRC so that a field edit reaches the field checks.
void reseal(std::vector<uint8_t>& frame) {
    std::span<const uint8_t> all(frame);
    storeLE32(&frame[68], crc32c(all.subspan(kFrameHeaderBytes), crc32c(all.first(68))));
}

std::vector<uint8_t> withLE32(std::vector<uint8_t> frame, size_t offset, uint32_t v) {
    storeLE32(&frame[offset], v);
    reseal(frame);
    return frame;
}

TEST(CloudIds, HexRoundTripsMostSignificantByteFirst) {
    const std::string hex = "00ff0123456789abcdef0123456789ab";
    const CloudId id = CloudId::fromHex(hex);
    EXPECT_EQ(id.bytes[0], 0x00);
    EXPECT_EQ(id.bytes[1], 0xff);
    EXPECT_EQ(id.bytes[15], 0xab);
    EXPECT_EQ(id.hex(), hex);
    EXPECT_TRUE(CloudId::isValidHex(hex));
    for (const char* bad :
         {"", "00ff", "00FF0123456789abcdef0123456789ab", "00ff0123456789abcdef0123456789abc",
          "g0ff0123456789abcdef0123456789ab"})
        EXPECT_THROW(CloudId::fromHex(bad), ProtocolError) << bad;
}

TEST(ChunkFrames, HeaderBytesFollowTheDocumentedLayout) {
    const auto f = makeFrame(95, 10, 2, 3);
    const std::vector<uint8_t>& b = f.frame;
    ASSERT_EQ(b.size(), kFrameHeaderBytes + f.payload.size());
    EXPECT_EQ(std::string(b.begin(), b.begin() + 4), "MCVF");
    EXPECT_EQ(b[4] | b[5] << 8, 1);  // protocol version
    EXPECT_EQ(b[6] | b[7] << 8, 1);  // frame type: chunks
    CloudId id;
    std::copy_n(b.begin() + 8, 16, id.bytes.begin());
    EXPECT_EQ(id.hex(), f.cloud.header().contentHash());
    EXPECT_EQ(loadLE32(&b[24]), 5u);   // sequence, low word
    EXPECT_EQ(loadLE32(&b[32]), 20u);  // first sample
    EXPECT_EQ(loadLE32(&b[40]), 2u);   // first chunk
    EXPECT_EQ(loadLE32(&b[48]), 30u);  // sample count
    EXPECT_EQ(loadLE32(&b[52]), 3u);   // chunk count
    EXPECT_EQ(b[56], 1);               // cloud format version
    EXPECT_EQ(b[57], 0);               // plain chunks
    EXPECT_EQ(b[58], 0);               // unorm16
    EXPECT_EQ(b[59], 0);               // attributes
    EXPECT_EQ(loadLE32(&b[60]), 0u);   // flags
    EXPECT_EQ(loadLE32(&b[64]), f.payload.size());
    std::span<const uint8_t> all(b);
    EXPECT_EQ(loadLE32(&b[68]), crc32c(all.subspan(72), crc32c(all.first(68))));
    // The payload is the chunks' bytes, untouched.
    EXPECT_TRUE(std::equal(f.payload.begin(), f.payload.end(), b.begin() + 72));
}

TEST(ChunkFrames, RoundTripWithoutCopyingThePayload) {
    const auto f =
        makeFrame(95, 10, 0, 10, PositionEncoding::Float32, {"normal_oct16", "gradmag_f16"});
    const FrameView v = decodeFrame(f.frame);
    EXPECT_EQ(v.header, f.header);
    EXPECT_EQ(v.header.layout, (ChunkLayout{1, 0, 1, 2}));
    EXPECT_EQ(v.payload.data(), f.frame.data() + kFrameHeaderBytes);
    EXPECT_EQ(v.payload.size(), f.payload.size());
    // Header and payload as two buffers are the same message as one.
    const auto head = encodeFrameHeader(f.header, f.payload);
    std::vector<uint8_t> joined(head.begin(), head.end());
    joined.insert(joined.end(), f.payload.begin(), f.payload.end());
    EXPECT_EQ(joined, f.frame);
}

TEST(ChunkFrames, TruncationAtEveryByteIsAnError) {
    const auto f = makeFrame(95, 10, 8, 2);  // chunk 9 is the last, with 5 samples
    for (size_t n = 0; n < f.frame.size(); ++n) {
        const std::span<const uint8_t> cut(f.frame.data(), n);
        SCOPED_TRACE(n);
        expectProtocolError([&] { decodeFrame(cut); },
                            n < kFrameHeaderBytes ? "a frame header is 72" : "frame is truncated");
    }
    std::vector<uint8_t> longer = f.frame;
    longer.push_back(0);
    expectProtocolError([&] { decodeFrame(longer); }, "bytes follow the payload");
}

TEST(ChunkFrames, OversizedLengthsFailBeforeAnyAllocation) {
    const auto f = makeFrame();
    // 2^31 payload bytes announced by a frame of a few hundred: refused by
    // the cap, whatever the CRC, with nothing allocated to find out.
    const auto huge = withLE32(f.frame, 64, 1u << 31);
    EXPECT_EQ(expectProtocolError([&] { decodeFrame(huge); },
                                  "payload length 2147483648 bytes exceeds the limit of 67108864"),
              ErrorCode::LimitExceeded);
    // The header alone is enough to refuse it: what a stream reader checks
    // before it reads the rest.
    const std::span<const uint8_t> head(huge.data(), kFrameHeaderBytes);
    EXPECT_EQ(expectProtocolError([&] { decodeFrameHeader(head, {}); }, "exceeds the limit"),
              ErrorCode::LimitExceeded);
    // A configured limit below the frame, and one above the absolute cap.
    DecodeLimits small;
    small.maxPayloadBytes = 100;
    expectProtocolError([&] { decodeFrame(f.frame, small); }, "exceeds the limit of 100 bytes");
    DecodeLimits lax;
    lax.maxPayloadBytes = UINT32_MAX;
    expectProtocolError([&] { decodeFrame(withLE32(f.frame, 64, 0xFFFFFFF0u), lax); },
                        "exceeds the limit of 1073741824 bytes");
    DecodeLimits fewChunks;
    fewChunks.maxChunks = 2;
    expectProtocolError([&] { decodeFrame(f.frame, fewChunks); }, "chunk count 3, expected 1 to 2");
}

TEST(ChunkFrames, ImpossibleCountsAreErrors) {
    const auto f = makeFrame();
    expectProtocolError([&] { decodeFrame(withLE32(f.frame, 52, 0)); }, "chunk count 0");
    expectProtocolError([&] { decodeFrame(withLE32(f.frame, 52, kMaxChunksPerFrame + 1)); },
                        "chunk count 65537, expected 1 to 65536");
    expectProtocolError([&] { decodeFrame(withLE32(f.frame, 48, 2)); },
                        "3 chunks but only 2 "
                        "samples");
    auto beyond = f.frame;
    storeLE32(&beyond[32], 0xFFFFFFFFu);
    storeLE32(&beyond[36], 0xFFFFFFFFu);
    reseal(beyond);
    expectProtocolError([&] { decodeFrame(beyond); }, "beyond any cloud");
    // Three chunks cannot fit in 47 bytes: each is at least 16.
    auto shortPayload = f.frame;
    shortPayload.resize(kFrameHeaderBytes + 47);
    storeLE32(&shortPayload[64], 47);
    reseal(shortPayload);
    expectProtocolError([&] { decodeFrame(shortPayload); }, "too short for 3 chunks");
}

TEST(ChunkFrames, UnknownTypesVersionsFlagsAndMagicsAreClearErrors) {
    const auto f = makeFrame();
    auto typed = f.frame;
    typed[6] = 4;
    reseal(typed);
    expectProtocolError([&] { decodeFrame(typed); },
                        "unknown frame type 4; protocol 1..4 knows 1 (chunks), 2 (coarse) and "
                        "3 (preview)");
    auto versioned = f.frame;
    versioned[4] = 5;
    reseal(versioned);
    expectProtocolError([&] { decodeFrame(versioned); },
                        "protocol version 5, but this build speaks 1..4");
    auto flagged = f.frame;
    flagged[63] = 0x80;
    reseal(flagged);
    expectProtocolError([&] { decodeFrame(flagged); }, "flags 2147483648, expected 0");
    auto text = f.frame;
    std::copy_n("{\"ty", 4, text.begin());
    expectProtocolError([&] { decodeFrame(text); },
                        "bad magic \"{\"ty\", expected \"MCVF\": the binary message is not");
}

TEST(ChunkFrames, EveryBitFlipIsCaught) {
    const auto f = makeFrame(95, 10, 8, 2, PositionEncoding::UNorm16, {"normal_oct16"});
    auto flipped = f.frame;
    for (size_t bit = 0; bit < 8 * flipped.size(); ++bit) {
        flipped[bit / 8] ^= uint8_t(1u << (bit % 8));
        EXPECT_THROW(decodeFrame(flipped), ProtocolError) << "bit " << bit;
        flipped[bit / 8] ^= uint8_t(1u << (bit % 8));
    }
    EXPECT_NO_THROW(decodeFrame(flipped));
}

TEST(ChunkFrames, SplitIntoTheCloudsChunks) {
    const auto f = makeFrame(95, 10, 7, 3);
    const auto chunks = frameChunks(f.cloud.header(), decodeFrame(f.frame));
    ASSERT_EQ(chunks.size(), 3u);
    const uint32_t sizes[] = {10, 10, 5};
    size_t offset = 0;
    for (size_t i = 0; i < chunks.size(); ++i) {
        EXPECT_EQ(chunks[i].index, 7 + i);
        EXPECT_EQ(chunks[i].firstSample, 70 + 10 * i);
        EXPECT_EQ(chunks[i].count, sizes[i]);
        EXPECT_EQ(chunks[i].bytes.data(), f.frame.data() + kFrameHeaderBytes + offset);
        EXPECT_EQ(chunks[i].bytes.size(), chunkBytes(f.cloud.header(), sizes[i]));
        offset += chunks[i].bytes.size();
    }
}

TEST(ChunkFrames, FramesOfAnotherCloudOrLayoutAreRefused) {
    const auto f = makeFrame(95, 10, 2, 3);
    const CloudHeader& cloud = f.cloud.header();
    // The frame's header as `edit` changes it, refused with `expected`.
    auto check = [&](auto edit, const std::string& expected) {
        FrameHeader h = f.header;
        edit(h);
        const std::vector<uint8_t> frame = encodeFrame(h, f.payload);
        expectProtocolError([&] { frameChunks(cloud, decodeFrame(frame)); }, expected);
    };
    // Chunks of 10 samples: chunk c's first sample is 10 c.
    auto startingAtChunk = [](uint64_t c) {
        return [c](FrameHeader& h) {
            h.firstChunk = c;
            h.firstSample = 10 * c;
        };
    };
    check([](FrameHeader& h) { h.cloud.bytes[3] ^= 1; },
          "but the stream's cloud is " + cloud.contentHash());
    check([](FrameHeader& h) { h.layout.positionEncoding = 1; },
          "chunk layout (format 1, coding 0, positions 1, 0 attributes) is not the cloud "
          "header's");
    check([](FrameHeader& h) { h.layout.coding = 1; },
          "chunk layout (format 1, coding 1, positions 0, 0 attributes)");
    check([](FrameHeader& h) { h.firstSample = 21; },
          "first sample 21 is not the first of chunk 2 (20)");
    check(startingAtChunk(8), "chunks [8, 11) beyond the cloud's 10");
    check([](FrameHeader& h) { h.sampleCount = 31; },
          "its chunks hold 30 samples, but its header says 31");
    check([](FrameHeader& h) { h.chunkCount = 2; }, "payload bytes after its 2 chunks");
    // Chunks 7, 8, 9: the payload's third chunk is not the last one's size.
    check(startingAtChunk(7), "chunk 9: holds 10 samples, but the cloud's chunk holds 5");
}

TEST(ChunkFrames, BrokenChunksInsideASealedFrameNameTheChunk) {
    const auto f = makeFrame(95, 10, 2, 3);
    const size_t second = kFrameHeaderBytes + chunkBytes(f.cloud.header(), 10);
    auto badMagic = f.frame;
    badMagic[second] = 'X';
    reseal(badMagic);
    expectProtocolError([&] { frameChunks(f.cloud.header(), decodeFrame(badMagic)); },
                        "chunk frame: 5: chunk 3: bad chunk magic");
    auto badLength = f.frame;
    storeLE32(&badLength[second + 8], 1u << 31);
    reseal(badLength);
    expectProtocolError([&] { frameChunks(f.cloud.header(), decodeFrame(badLength)); },
                        "chunk 3: payload length 2147483648 bytes");
    // A corrupted sample inside a chunk passes the frame (resealed) and the
    // split, and is caught by the chunk's own CRC when decoded.
    auto badSample = f.frame;
    badSample[second + 20] ^= 0x10;
    reseal(badSample);
    const auto chunks = frameChunks(f.cloud.header(), decodeFrame(badSample));
    EXPECT_THROW(decodeChunk(f.cloud.header(), chunks[1].bytes, chunks[1].index), CloudError);
}

}  // namespace
}  // namespace mcvr::protocol
