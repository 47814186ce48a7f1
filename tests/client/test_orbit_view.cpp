// The window's turning view without a window: chunks of a real set-coded
// cloud go into ReceivedChunks as frames would bring them, OrbitView draws
// them at a dragged view, and its still image must equal the offline
// renderer's of the same prefix at that view: count for count for X-ray
// images, and for shaded and depth-cued ones count for count with sums
// within the float partial sums' rounding, then bit for bit once the
// one-pass image is shown.

#include <cmath>
#include <sstream>

#include <gtest/gtest.h>

#include "client/orbit_view.h"
#include "client/received_chunks.h"
#include "core/cloud/chunk_schedule.h"
#include "core/cloud/cloud_reader.h"
#include "core/cloud/cloud_writer.h"
#include "core/image/image_quantization.h"
#include "core/sampling/preprocess.h"
#include "core/shading/display_brightness.h"
#include "core/shading/normal_pass.h"
#include "core/shading/weighted_image.h"
#include "core/util/error.h"
#include "core/volume_io/open_volume.h"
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

    explicit TestCloud(uint64_t samples, bool normals = false) {
        TempDir dir;
        writeNrrdVolume(dir.path(), "blob", 12);
        const auto volume = dir.path() / "blob.nhdr";
        PreprocessOptions o;
        const ChunkSizes sizes = ChunkSizes::parse("1K..4K", "chunks");
        o.coding = ChunkCoding::Set;
        o.chunkSchedule = sizes.schedule;
        o.chunkSamples = sizes.chunkSamples;
        o.samples = samples;
        PointCloud cloud = preprocess(*openVolume(volume), o);
        if (normals) addNormals(cloud, *openVolume(volume));
        std::ostringstream out;
        writeCloud(out, cloud);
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

    /// `render --mode` of the first `samples` at `view`.
    WeightedAccumulator offlineWeighted(uint64_t samples, const ViewParams& view, ImageSize size,
                                        RenderMode mode) const {
        std::istringstream in(bytes);
        const PointCloud cloud = readCloud(in, samples);
        return weightedImage(cloud, samples, Camera(cloud.header().volume, view, size), mode,
                             defaultScene(mode));
    }
};

client::ViewSettings settingsFor(RenderMode mode, ImageSize size, const ViewParams& view) {
    client::ViewSettings s;
    s.size = size;
    s.view = view;
    s.mode = mode;
    s.scene = defaultScene(mode);
    s.brightness = defaultBrightness(mode, s.scene);
    return s;
}

// Counts equal, and sums within the float partial sums' rounding
// (weighted_accumulator.h: 2.4e-4 of a pixel's sum), or equal bit for bit.
void expectSameImage(const WeightedAccumulator& a, const WeightedAccumulator& b, bool exact) {
    EXPECT_EQ(a.total(), b.total());
    ASSERT_EQ(a.counts().size(), b.counts().size());
    EXPECT_TRUE(std::equal(a.counts().begin(), a.counts().end(), b.counts().begin()))
        << "counts differ";
    ASSERT_EQ(a.sums().size(), b.sums().size());
    size_t unequal = 0, far = 0;
    for (size_t i = 0; i < a.sums().size(); ++i) {
        unequal += a.sums()[i] != b.sums()[i];
        far += std::abs(a.sums()[i] - b.sums()[i]) > 5e-4 * std::abs(b.sums()[i]);
    }
    EXPECT_EQ(far, 0u);
    if (exact) {
        EXPECT_EQ(unequal, 0u);
    }
}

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
    OrbitView orbit(cloud.header, received, settingsFor(RenderMode::XRay, size, start), 1e-6);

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

TEST(OrbitView, ShadedAndDepthCuedViewsTurnAndEndInTheOnePassImage) {
    const TestCloud cloud(60000, true);
    const ImageSize size{40, 32};
    ViewParams start;
    start.azimuthDeg = 30.0;
    start.elevationDeg = 20.0;
    for (const RenderMode mode : {RenderMode::Shaded, RenderMode::Depth}) {
        SCOPED_TRACE(renderModeName(mode));
        ReceivedChunks received;
        received.setCloud(cloud.header);
        const size_t half = cloud.chunks.size() / 2;
        received.add(std::span(cloud.chunks).first(half));
        OrbitView orbit(cloud.header, received, settingsFor(mode, size, start), 1e-6);
        EXPECT_EQ(orbit.channels(), mode == RenderMode::Shaded ? 3 : 1);
        orbit.drag(-12, 30);
        const ViewParams turned = orbit.view();
        EXPECT_EQ(turned.azimuthDeg, 30.0 - 12 * OrbitView::kDegreesPerPixel);

        // A frame after a drag: a whole-chunk prefix, the offline image of it.
        ASSERT_TRUE(orbit.update());
        ASSERT_NE(orbit.weightedImage(), nullptr);
        const uint64_t first = orbit.samples();
        EXPECT_GT(first, 0u);
        expectSameImage(*orbit.weightedImage(), cloud.offlineWeighted(first, turned, size, mode),
                        false);

        // Still, it refines to every chunk held and to those that arrive,
        // within rounding while the stream runs.
        while (orbit.update()) {
        }
        expectSameImage(*orbit.weightedImage(),
                        cloud.offlineWeighted(received.samples(half), turned, size, mode), false);
        received.add(std::span(cloud.chunks).subspan(half));
        while (orbit.update()) {
        }
        const uint64_t all = cloud.header.sampleCount;
        EXPECT_EQ(orbit.samples(), all);

        // Once the stream has ended, the image at rest is the one-pass
        // image, bit for bit, and Eq. 15 of it is render's.
        std::vector<double> asked;  // the azimuths of the one-pass images made
        orbit.setOnePass([&](const ViewParams& at) {
            asked.push_back(at.azimuthDeg);
            return cloud.offlineWeighted(all, at, size, mode);
        });
        ASSERT_TRUE(orbit.update());
        EXPECT_FALSE(orbit.update());
        EXPECT_EQ(asked, std::vector<double>{turned.azimuthDeg});
        const WeightedAccumulator offline = cloud.offlineWeighted(all, turned, size, mode);
        expectSameImage(*orbit.weightedImage(), offline, true);
        EXPECT_EQ(orbit.pixels(), quantize(offline, defaultBrightness(mode, defaultScene(mode))));

        // A drag after the end draws a prefix again, and at rest the
        // one-pass image of the new view.
        orbit.drag(8, 0);
        ASSERT_TRUE(orbit.update());
        while (orbit.update()) {
        }
        ViewParams again = turned;
        again.azimuthDeg += 8 * OrbitView::kDegreesPerPixel;
        EXPECT_EQ(asked, (std::vector<double>{turned.azimuthDeg, again.azimuthDeg}));
        expectSameImage(*orbit.weightedImage(), cloud.offlineWeighted(all, again, size, mode),
                        true);
    }
}

TEST(OrbitView, AShadedViewNeedsACloudWithNormals) {
    const TestCloud cloud(20000);
    ReceivedChunks received;
    received.setCloud(cloud.header);
    EXPECT_THROW(OrbitView(cloud.header, received,
                           settingsFor(RenderMode::Shaded, ImageSize{16, 16}, ViewParams{}), 0.03),
                 ArgumentError);
}

}  // namespace
}  // namespace mcvr::test
