// The vector loops leave the upper halves of the vector registers clean, so
// that the baseline code after them (the renderer's scalar loop, say) runs at
// its speed: one that did not, once, made every render after a quasi-Monte
// Carlo preprocessing run at about half speed, in the threads started later too.

#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

#include "core/cloud/chunk_codec.h"
#include "core/cloud/cloud_reader.h"
#include "core/cloud/cloud_writer.h"
#include "core/render/accumulator.h"
#include "core/render/camera.h"
#include "core/render/pixel_indices.h"
#include "core/render/pixel_map.h"
#include "core/render/sample_weights.h"
#include "core/sampling/preprocess.h"
#include "core/util/cpu_features.h"
#include "core/util/crc32c.h"
#include "tests/support/test_volumes.h"

namespace mcvr {
namespace {

class VectorState : public ::testing::Test {
  protected:
    void SetUp() override {
        if (!canTellUpperVectorState())
            GTEST_SKIP() << "this processor does not report the vector registers' state";
        ASSERT_FALSE(upperVectorStateInUse()) << "the state is in use before the test";
    }
};

TEST_F(VectorState, PreprocessingLeavesItClean) {
    const auto volume = test::makeLumpyVolume(23, 19, 17, 5);
    for (SamplingMethod m :
         {SamplingMethod::MonteCarlo, SamplingMethod::QuasiMonteCarlo, SamplingMethod::Hybrid})
        for (KernelType k : {KernelType::Box, KernelType::Tent, KernelType::BSpline})
            for (PositionEncoding e : {PositionEncoding::UNorm16, PositionEncoding::Float32}) {
                PreprocessOptions o;
                o.method = m;
                o.kernel = k;
                o.positions = e;
                o.samples = (1 << 15) - 1;
                o.chunkSamples = 4096;
                const PointCloud cloud = preprocess(*volume, o);
                EXPECT_FALSE(upperVectorStateInUse())
                    << "after " << methodName(m) << ", " << kernelName(k) << " kernel, "
                    << (e == PositionEncoding::UNorm16 ? "unorm16" : "float32");
            }
}

// Writing and reading a cloud (CRC32C, the chunk shuffle), set-coded
// chunks decoded whole and straight into an image, and rendering.
TEST_F(VectorState, FilesDecodingAndRenderingLeaveItClean) {
    const auto volume = test::makeLumpyVolume(23, 19, 17, 5);
    for (ChunkCoding coding : {ChunkCoding::Plain, ChunkCoding::Set}) {
        const char* name = coding == ChunkCoding::Set ? "set-coded" : "plain";
        PreprocessOptions o;
        o.samples = 100000;
        o.chunkSamples = 4096;
        o.coding = coding;
        const PointCloud cloud = preprocess(*volume, o);
        std::stringstream file;
        writeCloud(file, cloud);
        EXPECT_FALSE(upperVectorStateInUse()) << "after writing a " << name << " cloud";
        const PointCloud read = readCloud(file);
        EXPECT_FALSE(upperVectorStateInUse()) << "after reading a " << name << " cloud";

        const CloudHeader& header = cloud.header();
        std::vector<std::vector<uint8_t>> chunks;
        std::vector<ChunkBytes> refs;
        for (uint64_t c = 0; c < chunkCount(header); ++c)
            chunks.push_back(encodeChunk(header, cloud, firstSampleOfChunk(header, c),
                                         chunkSampleCount(header, c)));
        for (size_t c = 0; c < chunks.size(); ++c) refs.push_back({chunks[c], c});
        const ChunkDecoder decoder(header);
        DecodedChunk chunk;
        decoder.decode(chunks[0], 0, chunk);
        EXPECT_FALSE(upperVectorStateInUse()) << "after decoding a " << name << " chunk";

        ViewParams view;
        view.azimuthDeg = 30;
        view.elevationDeg = 20;
        const Camera camera(header.volume, view, ImageSize{64, 48});
        Accumulator image(camera.size());
        image.addChunks(decoder, refs, camera);
        EXPECT_FALSE(upperVectorStateInUse())
            << "after decoding " << name << " chunks into an image";
        image.add(header, read.positions(), camera);
        EXPECT_FALSE(upperVectorStateInUse()) << "after rendering a " << name << " cloud";
    }
}

// The render loops' vector entry points, each called alone (a merge's
// memset would clean the state after them): block projection in both
// precisions and projections, weight factors with each cue, and the
// folded CRC of a long input.
TEST_F(VectorState, RenderLoopsLeaveItClean) {
    const auto volume = test::makeLumpyVolume(23, 19, 17, 5);
    PreprocessOptions o;
    o.samples = 4096;
    const PointCloud cloud = preprocess(*volume, o);
    const CloudHeader& header = cloud.header();
    std::vector<uint32_t> index(4096);
    std::vector<float> factors(4 * 4096);
    for (bool perspective : {false, true}) {
        ViewParams view;
        view.azimuthDeg = 30;
        view.perspective = perspective;
        const Camera camera(header.volume, view, ImageSize{64, 48});
        const PixelIndexer indexer(
            PixelMap::forPositions(header, PositionEncoding::UNorm16, camera), camera.size());
        indexer.project(cloud.unorm16().data(), 4096, index.data());
        EXPECT_FALSE(upperVectorStateInUse()) << "after projecting, perspective " << perspective;
        for (DepthCue cue : {DepthCue{}, DepthCue{DepthCueKind::Linear, 1.0},
                             DepthCue{DepthCueKind::Exponential, 2.0}}) {
            const SampleWeights weights(header, PositionEncoding::UNorm16, camera, cue);
            weights.fill(cloud.unorm16().data(), index.data(), 4096, indexer.outside(), 4,
                         factors.data());
            EXPECT_FALSE(upperVectorStateInUse()) << "after weighting, " << depthCueName(cue.kind);
        }
    }
    const std::vector<uint8_t> bytes(100000, 7);
    crc32c(bytes);
    EXPECT_FALSE(upperVectorStateInUse()) << "after a long CRC";
}

}  // namespace
}  // namespace mcvr
