// One chunk: sizes, the exact byte layout, round trips for every layout, and
// decoding errors that name the chunk before anything is allocated.

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "core/cloud/chunk_codec.h"
#include "core/cloud/cloud_format.h"
#include "core/cloud/sample_attribute.h"
#include "core/util/crc32c.h"
#include "core/util/error.h"
#include "tests/core/cloud/cloud_fixtures.h"

namespace mcvr {
namespace {

using test::expectMentions;

const std::vector<std::string> kTwoAttributes = {"normal_oct16", "normal_oct32"};

std::string messageOf(const std::function<void()>& f) {
    return test::cloudErrorOf(f);
}

void refreshCrc(std::vector<uint8_t>& chunk) {
    const size_t body = chunk.size() - kCrcBytes;
    storeLE32(&chunk[body], crc32c(std::span(chunk).subspan(4, body - 4)));
}

TEST(SampleAttribute, RegistryFixesSizes) {
    EXPECT_EQ(attributeBytes("normal_oct16"), 2);
    EXPECT_EQ(attributeBytes("normal_oct32"), 4);
    EXPECT_EQ(attributeBytes("gradmag_f16"), 2);
    EXPECT_TRUE(isKnownAttribute("gradmag_f16"));
    EXPECT_FALSE(isKnownAttribute("curvature"));
    EXPECT_EQ(knownAttributes().size(), 3u);
    expectMentions(messageOf([] { attributeBytes("curvature"); }), {"curvature", "normal_oct16"});
}

TEST(ChunkCodec, SizesFollowTheLayout) {
    const CloudHeader u16 = test::makeHeader(100);
    const CloudHeader f32 = test::makeHeader(100, 10, PositionEncoding::Float32);
    const CloudHeader withAttributes =
        test::makeHeader(100, 10, PositionEncoding::UNorm16, {"normal_oct16", "gradmag_f16"});
    EXPECT_EQ(chunkBytes(u16, 0), 16u);
    EXPECT_EQ(chunkBytes(u16, 7), 16u + 6 * 7);
    EXPECT_EQ(chunkBytes(f32, 7), 16u + 12 * 7);
    EXPECT_EQ(chunkPayloadBytes(withAttributes, 7), 10u * 7);
    EXPECT_EQ(sampleBytes(withAttributes), 10u);

    EXPECT_EQ(chunkCount(test::makeHeader(0)), 0u);
    EXPECT_EQ(chunkCount(test::makeHeader(1)), 1u);
    EXPECT_EQ(chunkCount(test::makeHeader(20)), 2u);
    EXPECT_EQ(chunkCount(test::makeHeader(21)), 3u);
    EXPECT_EQ(chunkSampleCount(test::makeHeader(21), 1), 10u);
    EXPECT_EQ(chunkSampleCount(test::makeHeader(21), 2), 1u);
}

TEST(ChunkCodec, ByteLayoutIsLittleEndianAndCrcCoversCountLengthPayload) {
    PointCloud cloud(test::makeHeader(1));
    cloud.unorm16()[0] = 0x0102;
    cloud.unorm16()[1] = 0xA0B0;
    cloud.unorm16()[2] = 0xFFFE;
    const std::vector<uint8_t> bytes = encodeChunk(cloud.header(), cloud, 0, 1);
    const std::vector<uint8_t> expected = {'C', 'H', 'N', 'K',  // magic
                                           1, 0, 0, 0,          // sample count
                                           6, 0, 0, 0,          // payload length
                                           // x, y, z, each little-endian
                                           0x02, 0x01, 0xB0, 0xA0, 0xFE, 0xFF};
    ASSERT_EQ(bytes.size(), expected.size() + 4);
    EXPECT_TRUE(std::equal(expected.begin(), expected.end(), bytes.begin()));
    const uint32_t crc = crc32c(std::span(expected).subspan(4));
    EXPECT_EQ(loadLE32(&bytes[18]), crc);
}

struct Layout {
    PositionEncoding encoding;
    std::vector<std::string> attributes;
};

TEST(ChunkCodec, RoundTripsEveryLayoutAndChunkSize) {
    const std::vector<Layout> layouts = {{PositionEncoding::UNorm16, {}},
                                         {PositionEncoding::Float32, {}},
                                         {PositionEncoding::UNorm16, kTwoAttributes},
                                         {PositionEncoding::Float32, kTwoAttributes}};
    for (const Layout& layout : layouts) {
        for (uint64_t samples : {0ull, 1ull, 10ull, 25ull}) {
            const PointCloud cloud =
                test::makeCloud(samples, 10, layout.encoding, layout.attributes);
            const CloudHeader& h = cloud.header();
            uint64_t first = 0;
            for (uint64_t c = 0; c < std::max<uint64_t>(chunkCount(h), 1); ++c) {
                const uint32_t n = samples == 0 ? 0 : chunkSampleCount(h, c);
                const std::vector<uint8_t> bytes = encodeChunk(h, cloud, first, n);
                ASSERT_EQ(bytes.size(), chunkBytes(h, n));
                const DecodedChunk d = decodeChunk(h, bytes, c);
                ASSERT_EQ(d.count, n);
                const PositionBlock block = d.positions();
                EXPECT_EQ(block.count, n);
                EXPECT_EQ(block.encoding, layout.encoding);
                if (layout.encoding == PositionEncoding::UNorm16) {
                    ASSERT_EQ(d.unorm16.size(), 3 * size_t(n));
                    EXPECT_TRUE(d.float32.empty());
                    EXPECT_TRUE(std::equal(d.unorm16.begin(), d.unorm16.end(),
                                           cloud.unorm16().begin() + 3 * first));
                } else {
                    ASSERT_EQ(d.float32.size(), 3 * size_t(n));
                    EXPECT_TRUE(d.float32.empty() ||  // memcmp must not see null pointers
                                std::memcmp(d.float32.data(), cloud.float32().data() + 3 * first,
                                            d.float32.size() * sizeof(float)) == 0);
                }
                ASSERT_EQ(d.attributes.size(), layout.attributes.size());
                for (size_t a = 0; a < d.attributes.size(); ++a) {
                    const size_t stride = size_t(cloud.attributeStride(a));
                    ASSERT_EQ(d.attributes[a].size(), n * stride);
                    EXPECT_TRUE(std::equal(d.attributes[a].begin(), d.attributes[a].end(),
                                           cloud.attribute(a).begin() + first * stride));
                }
                first += n;
            }
            EXPECT_EQ(first, samples);
        }
    }
}

TEST(ChunkCodec, EncodeRejectsBadArguments) {
    const PointCloud cloud = test::makeCloud(25);
    const CloudHeader& h = cloud.header();
    EXPECT_THROW(encodeChunk(h, cloud, 20, 6), ArgumentError);
    EXPECT_THROW(encodeChunk(h, cloud, 26, 0), ArgumentError);
    EXPECT_THROW(encodeChunk(h, cloud, 0, 11), ArgumentError);
    EXPECT_THROW(encodeChunk(test::makeHeader(25, 10, PositionEncoding::Float32), cloud, 0, 10),
                 ArgumentError);
    EXPECT_THROW(encodeChunk(test::makeHeader(25, 10, PositionEncoding::UNorm16, {"gradmag_f16"}),
                             cloud, 0, 10),
                 ArgumentError);
    PointCloud resized = cloud;
    resized.header().sampleCount = 30;  // storage not resized
    EXPECT_THROW(encodeChunk(resized.header(), resized, 20, 10), ArgumentError);
}

class ChunkDecodeErrors : public ::testing::Test {
  protected:
    PointCloud cloud = test::makeCloud(25, 10, PositionEncoding::UNorm16, kTwoAttributes);
    const CloudHeader& h = cloud.header();
    std::vector<uint8_t> chunk = encodeChunk(h, cloud, 10, 10);

    std::string decodeMessage(const std::vector<uint8_t>& bytes) {
        return messageOf([&] { decodeChunk(h, bytes, 7); });
    }
};

TEST_F(ChunkDecodeErrors, PayloadByteFlipIsACrcError) {
    for (size_t at : {size_t(12), size_t(40), chunk.size() - 5}) {
        std::vector<uint8_t> bad = chunk;
        bad[at] ^= 0x10;
        expectMentions(decodeMessage(bad), {"chunk 7", "CRC32C mismatch"});
    }
    std::vector<uint8_t> badCrc = chunk;
    badCrc.back() ^= 1;
    expectMentions(decodeMessage(badCrc), {"chunk 7", "CRC32C mismatch"});
}

TEST_F(ChunkDecodeErrors, BadMagic) {
    std::vector<uint8_t> bad = chunk;
    bad[0] = 'X';
    expectMentions(decodeMessage(bad), {"chunk 7", "magic", "XHNK"});
}

TEST_F(ChunkDecodeErrors, ImpossibleLengthsFailBeforeAllocating) {
    std::vector<uint8_t> bad = chunk;
    storeLE32(&bad[8], 1u << 31);
    expectMentions(decodeMessage(bad), {"chunk 7", "payload length 2147483648"});
    storeLE32(&bad[8], std::numeric_limits<uint32_t>::max());
    expectMentions(decodeMessage(bad), {"chunk 7", "payload length 4294967295"});

    bad = chunk;
    storeLE32(&bad[4], 0x7FFFFFFF);  // more samples than a chunk may hold
    expectMentions(decodeMessage(bad), {"chunk 7", "2147483647 samples", "at most 10"});

    // A consistent count, length and size: only the CRC, which covers the
    // count and the length too, shows that the chunk was altered.
    const size_t payload9 = chunkPayloadBytes(h, 9);
    bad.assign(chunk.begin(), chunk.begin() + long(kChunkPrefixBytes + payload9));
    storeLE32(&bad[4], 9);
    storeLE32(&bad[8], uint32_t(payload9));
    bad.insert(bad.end(), chunk.end() - kCrcBytes, chunk.end());
    expectMentions(decodeMessage(bad), {"chunk 7", "CRC32C mismatch"});
}

TEST_F(ChunkDecodeErrors, SizeMustMatchTheBytesGiven) {
    for (size_t keep : {size_t(0), size_t(11), size_t(12), chunk.size() - 1}) {
        const std::vector<uint8_t> cut(chunk.begin(), chunk.begin() + long(keep));
        expectMentions(decodeMessage(cut), {"chunk 7"});
    }
    std::vector<uint8_t> longer = chunk;
    longer.push_back(0);
    expectMentions(decodeMessage(longer), {"chunk 7", "bytes given"});
    EXPECT_NO_THROW(decodeChunkPrefix(h, std::span(chunk).first(12), 7));
}

TEST(ChunkCodec, NonFiniteFloatPositionsAreRejected) {
    const PointCloud cloud = test::makeCloud(4, 10, PositionEncoding::Float32);
    std::vector<uint8_t> chunk = encodeChunk(cloud.header(), cloud, 0, 4);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    std::memcpy(&chunk[12 + 12 * 2 + 4], &nan, 4);  // sample 2, y
    refreshCrc(chunk);
    expectMentions(messageOf([&] { decodeChunk(cloud.header(), chunk, 3); }),
                   {"chunk 3", "sample 2", "non-finite"});
}

TEST(ChunkCodec, PositionBlockOfADecodedChunk) {
    const PointCloud cloud = test::makeCloud(10);
    const DecodedChunk d =
        decodeChunk(cloud.header(), encodeChunk(cloud.header(), cloud, 0, 10), 0);
    const PositionBlock tail = d.positions().subblock(4, 6);
    EXPECT_EQ(tail.count, 6u);
    EXPECT_EQ(tail.unorm16, d.unorm16.data() + 12);
    EXPECT_EQ(tail.float32, nullptr);
}

}  // namespace
}  // namespace mcvr
