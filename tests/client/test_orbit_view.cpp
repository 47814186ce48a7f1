// The window's turning view without a window: chunks of a real set-coded
// cloud go into ReceivedChunks as frames would bring them, OrbitView draws
// them at a dragged view, and its still image must equal the offline
// renderer's of the same prefix at that view, count for count.

#include <sstream>

#include <gtest/gtest.h>

#include "client/orbit_view.h"
#include "client/received_chunks.h"
#include "core/cloud/chunk_schedule.h"
#include "core/cloud/cloud_reader.h"
#include "core/cloud/cloud_writer.h"
#include "core/sampling/preprocess.h"
#include "core/util/error.h"
#include "core/volume/open_volume.h"
#include "tests/server/server_fixture.h"

namespace mcvr::test {
namespace {

using client::OrbitView;
using client::ReceivedChunks;

/// A set-coded cloud of the fixture's blob, as its file's bytes.
struct TestCloud {
    std::string bytes;
    CloudHeader header;
    std::vector<protocol::FrameChunk> chunks;  ///< views into `bytes`

    explicit TestCloud(uint64_t samples) {
        TempDir dir;
        writeNrrdVolume(dir.path(), "blob", 12);
        PreprocessOptions o;
        const ChunkSizes sizes = ChunkSizes::parse("1K..4K", "chunks");
        o.coding = ChunkCoding::Set;
        o.chunkSchedule = sizes.schedule;
        o.chunkSamples = sizes.chunkSamples;
        o.samples = samples;
        std::ostringstream out;
        writeCloud(out, preprocess(*openVolume(dir.path() / "blob.nhdr"), o));
        bytes = out.str();
        std::istringstream in(bytes);
        CloudReader reader(in);
        header = reader.header();
        std::vector<uint64_t> sizesRead;
        uint64_t total = 0;
        while (reader.next()) total += sizesRead.emplace_back(reader.lastChunkBytes());
        // The chunks fill the file after its header.
        size_t at = bytes.size() - total;
        for (size_t i = 0; i < sizesRead.size(); ++i) {
            const auto* p = reinterpret_cast<const uint8_t*>(bytes.data()) + at;
            chunks.push_back(
                {i, firstSampleOfChunk(header, i),
                 uint32_t(firstSampleOfChunk(header, i + 1) - firstSampleOfChunk(header, i)),
                 std::span(p, sizesRead[i])});
            at += sizesRead[i];
        }
    }

    /// The offline renderer's counts of the first `samples` at `view`.
    Accumulator offline(uint64_t samples, const ViewParams& view, ImageSize size) const {
        std::istringstream in(bytes);
        const PointCloud cloud = readCloud(in, samples);
        Accumulator acc(size);
        acc.add(cloud.header(), cloud.positions(), Camera(cloud.header().volume, view, size));
        return acc;
    }
};

void expectEqualCounts(const Accumulator& a, const Accumulator& b) {
    EXPECT_EQ(a.total(), b.total());
    ASSERT_EQ(a.counts().size(), b.counts().size());
    EXPECT_TRUE(std::equal(a.counts().begin(), a.counts().end(), b.counts().begin()))
        << "counts differ";
}

TEST(ReceivedChunks, KeepsChunksInOrderAndFindsPrefixesNearACount) {
    const TestCloud cloud(20000);
    ReceivedChunks r;
    r.setCloud(cloud.header);
    EXPECT_EQ(r.chunksNear(5000), 0u);  // nothing held
    // 1K + 2K + 4K + 4K + ...: ends at 1024, 3072, 7168, 11264, ...
    r.add(std::span(cloud.chunks).first(3));
    EXPECT_EQ(r.count(), 3u);
    EXPECT_EQ(r.samples(3), 7168u);
    EXPECT_EQ(r.chunksNear(0), 1u);  // at least one chunk
    EXPECT_EQ(r.chunksNear(2000), 1u);
    EXPECT_EQ(r.chunksNear(2100), 2u);
    EXPECT_EQ(r.chunksNear(100000), 3u);  // at most what is held
    EXPECT_THROW(r.add(std::span(cloud.chunks).subspan(4, 1)), ArgumentError);  // a gap
    const auto range = r.range(1, 3);
    ASSERT_EQ(range.size(), 2u);
    EXPECT_EQ(range[0].index, 1u);
    EXPECT_TRUE(std::equal(range[1].bytes.begin(), range[1].bytes.end(),
                           cloud.chunks[2].bytes.begin(), cloud.chunks[2].bytes.end()));
}

TEST(OrbitView, ADragTurnsTheViewAndTheStillImageIsTheOfflineRenderThere) {
    const TestCloud cloud(60000);
    const ImageSize size{40, 32};
    ReceivedChunks received;
    received.setCloud(cloud.header);
    const size_t half = cloud.chunks.size() / 2;
    received.add(std::span(cloud.chunks).first(half));
    ViewParams start;
    start.azimuthDeg = 30.0;
    start.elevationDeg = 20.0;
    OrbitView orbit(cloud.header, received, start, size, 1e-6);

    // Documented rate: right turns the azimuth up, up (negative y) lowers
    // the elevation, which stops at -90.
    orbit.drag(10, -20);
    EXPECT_EQ(orbit.view().azimuthDeg, 30.0 + 10 * OrbitView::kDegreesPerPixel);
    EXPECT_EQ(orbit.view().elevationDeg, 20.0 - 20 * OrbitView::kDegreesPerPixel);
    orbit.drag(0, -1000);
    EXPECT_EQ(orbit.view().elevationDeg, -90.0);
    orbit.drag(-4, 300);
    const ViewParams turned = orbit.view();

    // A frame after a drag is a prefix of whole chunks, within what is held.
    ASSERT_TRUE(orbit.update());
    EXPECT_EQ(orbit.drags().frames, 1u);
    EXPECT_GT(orbit.image().total(), 0u);
    EXPECT_LE(orbit.image().total(), received.samples(half));
    expectEqualCounts(orbit.image(), cloud.offline(orbit.image().total(), turned, size));

    // Still, it refines to every chunk held, then to those that arrive.
    while (orbit.update()) {
    }
    expectEqualCounts(orbit.image(), cloud.offline(received.samples(half), turned, size));
    received.add(std::span(cloud.chunks).subspan(half));
    while (orbit.update()) {
    }
    expectEqualCounts(orbit.image(), cloud.offline(cloud.header.sampleCount, turned, size));
    EXPECT_FALSE(orbit.update());

    // With a budget of a microsecond, a drag draws less than is held once
    // the drawing rate is known (it was timed while refining).
    orbit.drag(1, 0);
    ASSERT_TRUE(orbit.update());
    EXPECT_LT(orbit.image().total(), cloud.header.sampleCount);
    EXPECT_LT(orbit.drags().fewestSamples, orbit.drags().heldAtFewest);
}

}  // namespace
}  // namespace mcvr::test
