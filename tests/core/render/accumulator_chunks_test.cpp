// Accumulator::addChunks, which projects set-coded positions batch by batch
// as they are decoded: its image equals decoding every chunk and add()ing
// it, count for count, for both position encodings, orthographic and
// perspective views, plain and set-coded clouds; a bad chunk leaves the
// image as it was.

#include <gtest/gtest.h>

#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "core/cloud/chunk_codec.h"
#include "core/cloud/cloud_format.h"
#include "core/render/accumulator.h"
#include "core/sampling/preprocess.h"
#include "core/util/crc32c.h"
#include "core/util/error.h"
#include "core/volume_io/open_volume.h"
#include "tests/core/cloud/cloud_fixtures.h"

namespace mcvr {
namespace {

struct EncodedCloud {
    CloudHeader header;
    std::vector<std::vector<uint8_t>> chunks;

    explicit EncodedCloud(const PointCloud& cloud) : header(cloud.header()) {
        for (uint64_t c = 0; c < chunkCount(header); ++c)
            chunks.push_back(encodeChunk(header, cloud, firstSampleOfChunk(header, c),
                                         chunkSampleCount(header, c)));
    }

    std::vector<ChunkBytes> refs() const {
        std::vector<ChunkBytes> r;
        for (size_t c = 0; c < chunks.size(); ++c) r.push_back({chunks[c], c});
        return r;
    }

    // The path addChunks must match: decode each chunk whole, then add it.
    Accumulator decodeThenAdd(const Camera& camera) const {
        const ChunkDecoder decoder(header);
        Accumulator image(camera.size());
        DecodedChunk chunk;
        for (size_t c = 0; c < chunks.size(); ++c) {
            decoder.decode(chunks[c], c, chunk);
            image.add(header, chunk.positions(), camera);
        }
        return image;
    }
};

std::vector<ViewParams> views() {
    std::vector<ViewParams> v(4);
    v[1].azimuthDeg = 30;
    v[1].elevationDeg = 20;
    v[2].azimuthDeg = 200;
    v[2].zoom = 3;  // most samples outside the image
    v[2].panX = 0.2;
    v[3].perspective = true;
    v[3].azimuthDeg = 70;
    v[3].elevationDeg = -30;
    v[3].distance = 1.2;  // the eye close: many samples outside the field of view
    return v;
}

void expectSameImage(const EncodedCloud& cloud, ImageSize size) {
    const ChunkDecoder decoder(cloud.header);
    for (const ViewParams& view : views()) {
        SCOPED_TRACE(testing::Message() << "azimuth " << view.azimuthDeg << " zoom " << view.zoom
                                        << (view.perspective ? " perspective" : ""));
        const Camera camera(cloud.header.volume, view, size);
        const Accumulator expected = cloud.decodeThenAdd(camera);
        Accumulator fused(size);
        fused.addChunks(decoder, cloud.refs(), camera);
        EXPECT_EQ(fused.total(), expected.total());
        ASSERT_TRUE(std::equal(fused.counts().begin(), fused.counts().end(),
                               expected.counts().begin(), expected.counts().end()));
        // Some samples land in the image, and for the zoomed views not all.
        uint64_t inside = 0;
        for (uint32_t c : fused.counts()) inside += c;
        EXPECT_GT(inside, 0u);
        if (view.zoom > 1 || view.perspective) {
            EXPECT_LT(inside, fused.total());
        }
    }
}

TEST(AccumulatorChunks, SetCodedEqualsDecodeThenAddForBothEncodings) {
    for (PositionEncoding e : {PositionEncoding::UNorm16, PositionEncoding::Float32}) {
        SCOPED_TRACE(encodingName(e));
        // Chunks that end inside a batch and inside a gap block.
        const CloudHeader h = test::makeSetHeader(20000, {1, 37, 700}, 4096, 0.125, e);
        expectSameImage(EncodedCloud(test::makeCloudFor(h, 11)), {61, 47});
    }
}

TEST(AccumulatorChunks, PlainChunksEqualDecodeThenAdd) {
    for (PositionEncoding e : {PositionEncoding::UNorm16, PositionEncoding::Float32}) {
        SCOPED_TRACE(encodingName(e));
        expectSameImage(EncodedCloud(test::makeCloud(5000, 1500, e)), {40, 30});
    }
}

TEST(AccumulatorChunks, EngineCloudEqualsDecodeThenAdd) {
    // The embedded CT, set-coded at a quarter voxel with a growing schedule:
    // dense regions where many curve neighbours share a pixel.
    auto source = openVolume(std::filesystem::path(MCVR_SOURCE_DIR) / "data/engine.nhdr");
    PreprocessOptions o;
    o.samples = uint64_t(1) << 20;
    o.coding = ChunkCoding::Set;
    o.chunkSchedule = {4096, 16384};
    expectSameImage(EncodedCloud(preprocess(*source, o)), {128, 128});
}

TEST(AccumulatorChunks, AddsUpAcrossCalls) {
    const EncodedCloud cloud(test::makeCloudFor(test::makeSetHeader(9000, {}, 1000, 0.25), 3));
    const Camera camera(cloud.header.volume, views()[1], {32, 32});
    const ChunkDecoder decoder(cloud.header);
    const std::vector<ChunkBytes> all = cloud.refs();
    Accumulator once(camera.size()), inParts(camera.size());
    once.addChunks(decoder, all, camera);
    for (size_t c = all.size(); c-- > 0;) inParts.addChunks(decoder, {&all[c], 1}, camera);
    EXPECT_EQ(inParts.total(), 9000u);
    EXPECT_TRUE(std::equal(once.counts().begin(), once.counts().end(), inParts.counts().begin(),
                           inParts.counts().end()));
}

class AccumulatorChunkErrors : public ::testing::Test {
  protected:
    EncodedCloud cloud{test::makeCloudFor(test::makeSetHeader(8000, {}, 2000, 0.25), 5)};
    ChunkDecoder decoder{cloud.header};
    Camera camera{cloud.header.volume, ViewParams{}, {24, 24}};

    // Adds all chunks (the bad one last) to an image holding chunk 0 and
    // expects a CloudError naming chunk 3 and the image unchanged.
    void expectRejected(const std::string& what) {
        Accumulator image(camera.size());
        const std::vector<ChunkBytes> all = cloud.refs();
        image.addChunks(decoder, {all.data(), 1}, camera);
        const std::vector<uint32_t> before(image.counts().begin(), image.counts().end());
        try {
            image.addChunks(decoder, all, camera);
            FAIL() << "accepted a chunk with " << what;
        } catch (const CloudError& e) {
            EXPECT_EQ(std::string(e.what()).rfind("chunk 3: ", 0), 0u) << e.what();
        }
        EXPECT_EQ(image.total(), 2000u);
        EXPECT_TRUE(
            std::equal(before.begin(), before.end(), image.counts().begin(), image.counts().end()));
        // The image still works: the good chunks add as before.
        image.addChunks(decoder, {all.data() + 1, 2}, camera);
        EXPECT_EQ(image.total(), 6000u);
    }
};

TEST_F(AccumulatorChunkErrors, CrcMismatchLeavesTheImage) {
    cloud.chunks[3][kChunkPrefixBytes + 9] ^= 0x40;
    expectRejected("a flipped byte");
}

TEST_F(AccumulatorChunkErrors, ForgedStreamLeavesTheImage) {
    // A stream one byte longer than its gaps, with a valid CRC: found only
    // after every position of the chunk was decoded and projected.
    std::vector<uint8_t>& chunk = cloud.chunks[3];
    const size_t streamAt = kChunkPrefixBytes + 4;
    chunk.insert(chunk.begin() + long(streamAt + loadLE32(&chunk[kChunkPrefixBytes])), 0xff);
    storeLE32(&chunk[kChunkPrefixBytes], loadLE32(&chunk[kChunkPrefixBytes]) + 1);
    storeLE32(&chunk[8], loadLE32(&chunk[8]) + 1);
    storeLE32(&chunk[chunk.size() - 4], crc32c(std::span(chunk).subspan(4, chunk.size() - 8)));
    expectRejected("a stream that does not end at its length");
}

TEST_F(AccumulatorChunkErrors, CameraOfAnotherSizeIsAnArgumentError) {
    Accumulator image({25, 24});
    EXPECT_THROW(image.addChunks(decoder, cloud.refs(), camera), ArgumentError);
    EXPECT_EQ(image.total(), 0u);
}

}  // namespace
}  // namespace mcvr
