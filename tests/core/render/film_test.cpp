// Film, the one path from samples to pixels: for every mode its image is
// its engine's (Accumulator, WeightedAccumulator) bit for bit; every route
// in (decoded blocks, plain and set-coded chunk bytes, a chunk's first
// samples, a cloud's samples in one pass) gives the image of the same
// samples; its error estimate predicts how two independent images differ
// (fixed seeds); and its files and encoded images hold its pixels.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "core/cloud/chunk_schedule.h"
#include "core/cloud/cloud_reader.h"
#include "core/cloud/cloud_writer.h"
#include "core/image/image_io.h"
#include "core/render/film.h"
#include "core/sampling/preprocess.h"
#include "core/shading/display_brightness.h"
#include "core/shading/normal_pass.h"
#include "core/shading/shading_table.h"
#include "core/shading/weighted_image.h"
#include "core/util/error.h"
#include "core/volume_io/open_volume.h"
#include "tests/core/cloud/cloud_fixtures.h"
#include "tests/core/volume/volume_test_files.h"

namespace mcvr {
namespace {

namespace fs = std::filesystem;

const RenderMode kModes[] = {RenderMode::XRay, RenderMode::Shaded, RenderMode::Depth};

fs::path enginePath() {
    return fs::path(MCVR_SOURCE_DIR) / "data/engine.nhdr";
}

/// The embedded CT sampled by Monte Carlo, with normals.
PointCloud engineCloud(uint64_t samples, uint64_t seed, ChunkCoding coding) {
    PreprocessOptions o;
    o.samples = samples;
    o.seed = seed;
    o.coding = coding;
    o.chunkSamples = 16384;
    o.chunkSchedule = {4096, 8192};
    PointCloud cloud = preprocess(*openVolume(enginePath()), o);
    addNormals(cloud, *openVolume(enginePath()));
    return cloud;
}

/// A cloud as its file's bytes, and the framed bytes of each chunk.
struct CloudFile {
    std::string bytes;
    CloudHeader header;
    std::vector<ChunkBytes> chunks;  ///< views into `bytes`

    explicit CloudFile(const PointCloud& cloud) : bytes(test::cloudBytes(cloud)) {
        std::istringstream in(bytes);
        CloudReader reader(in);
        header = reader.header();
        // The chunks follow the file's header, one after the other.
        const auto* data = reinterpret_cast<const uint8_t*>(bytes.data());
        size_t at = encodeFileHeader(header).size();
        for (uint64_t i = 0; reader.next(); ++i) {
            chunks.push_back({{data + at, reader.lastChunkBytes()}, i});
            at += reader.lastChunkBytes();
        }
        EXPECT_EQ(at, bytes.size());
    }

    /// The first `samples` as readCloud loads them.
    PointCloud prefix(uint64_t samples) const {
        std::istringstream in(bytes);
        return readCloud(in, samples);
    }
};

FilmSettings settingsFor(RenderMode mode, ImageSize size) {
    FilmSettings s;
    s.size = size;
    s.mode = mode;
    s.scene = defaultScene(mode);
    s.brightness = defaultBrightness(mode, s.scene);
    return s;
}

Camera cameraFor(const CloudHeader& header, ImageSize size, double zoom = 1.0) {
    ViewParams v;
    v.azimuthDeg = 30.0;
    v.elevationDeg = 20.0;
    v.zoom = zoom;
    return Camera(header.volume, v, size);
}

/// Counts equal; sums within the float partial sums' rounding
/// (weighted_accumulator.h) or, when `exact`, equal bit for bit.
void expectSameImage(const Film& a, const Film& b, bool exact) {
    EXPECT_EQ(a.samples(), b.samples());
    if (a.counts()) {
        ASSERT_NE(b.counts(), nullptr);
        const auto x = a.counts()->counts(), y = b.counts()->counts();
        EXPECT_TRUE(std::equal(x.begin(), x.end(), y.begin(), y.end())) << "counts differ";
        return;
    }
    ASSERT_NE(a.weights(), nullptr);
    ASSERT_NE(b.weights(), nullptr);
    const auto x = a.weights()->counts(), y = b.weights()->counts();
    EXPECT_TRUE(std::equal(x.begin(), x.end(), y.begin(), y.end())) << "counts differ";
    const auto s = a.weights()->sums(), t = b.weights()->sums();
    ASSERT_EQ(s.size(), t.size());
    size_t unequal = 0, far = 0;
    for (size_t i = 0; i < s.size(); ++i) {
        unequal += s[i] != t[i];
        far += std::abs(s[i] - t[i]) > 5e-4 * std::abs(t[i]);
    }
    EXPECT_EQ(far, 0u);
    if (exact) {
        EXPECT_EQ(unequal, 0u);
    }
}

class FilmTest : public ::testing::Test {
  protected:
    static void SetUpTestSuite() {
        plain_ = new CloudFile(engineCloud(200000, 1, ChunkCoding::Plain));
        set_ = new CloudFile(engineCloud(200000, 1, ChunkCoding::Set));
    }
    static void TearDownTestSuite() {
        delete plain_;
        delete set_;
    }
    static const CloudFile& file(ChunkCoding coding) {
        return coding == ChunkCoding::Set ? *set_ : *plain_;
    }

    static inline CloudFile* plain_ = nullptr;
    static inline CloudFile* set_ = nullptr;
    const ImageSize size_{48, 40};
};

TEST_F(FilmTest, AnXRayFilmIsItsAccumulatorsImage) {
    const PointCloud cloud = plain_->prefix(kAllSamples);
    const Camera camera = cameraFor(cloud.header(), size_);
    const FilmSettings settings = settingsFor(RenderMode::XRay, size_);
    Film film(cloud.header(), settings);
    film.addSamples(cloud, 0, cloud.size(), camera);
    Accumulator acc(size_);
    acc.add(cloud.header(), cloud.positions(), camera);

    ASSERT_NE(film.counts(), nullptr);
    EXPECT_EQ(film.weights(), nullptr);
    EXPECT_TRUE(film.splitInvariant());
    EXPECT_EQ(film.channels(), 1);
    EXPECT_EQ(film.samples(), cloud.size());
    EXPECT_EQ(film.pixels(), quantize(acc, settings.brightness));
    EXPECT_EQ(film.intensity(), acc.intensity());
    EXPECT_EQ(film.estimatedRmsGray(), estimatedRmsGray(acc, settings.brightness));
    const std::vector<uint8_t> pixels = film.pixels();
    EXPECT_GT(*std::max_element(pixels.begin(), pixels.end()), 0);
}

TEST_F(FilmTest, AWeightedFilmIsTheOnePassImageOfItsSamples) {
    const PointCloud cloud = plain_->prefix(150000);
    const Camera camera = cameraFor(cloud.header(), size_);
    for (const RenderMode mode : {RenderMode::Shaded, RenderMode::Depth}) {
        SCOPED_TRACE(renderModeName(mode));
        const FilmSettings settings = settingsFor(mode, size_);
        Film film(cloud.header(), settings);
        film.addSamples(cloud, 0, kAllSamples, camera);

        // The engine's own one pass over the same samples.
        const ShadingTable table(settings.scene);
        const auto normals = cloud.attribute(*cloud.findAttribute(kNormalAttribute));
        WeightedAccumulator acc(size_, renderModeChannels(mode));
        acc.add(cloud.header(), cloud.positions(),
                mode == RenderMode::Shaded ? normals : std::span<const uint8_t>(), camera,
                {mode == RenderMode::Shaded ? &table : nullptr, settings.scene.depthCue});

        ASSERT_NE(film.weights(), nullptr);
        EXPECT_FALSE(film.splitInvariant());
        EXPECT_EQ(film.channels(), renderModeChannels(mode));
        EXPECT_EQ(film.pixels(), quantize(acc, settings.brightness));
        EXPECT_EQ(film.intensity(), acc.intensity());
        EXPECT_EQ(film.estimatedRmsGray(), estimatedRmsGray(acc, settings.brightness));
        const auto a = film.weights()->sums(), b = acc.sums();
        EXPECT_TRUE(std::equal(a.begin(), a.end(), b.begin(), b.end())) << "sums differ";

        // weightedImage() is this film's image.
        const WeightedAccumulator onePass =
            weightedImage(cloud, cloud.size(), camera, mode, settings.scene);
        const Film adopted(cloud.header(), settings,
                           weightedImage(cloud, cloud.size(), camera, mode, settings.scene));
        expectSameImage(adopted, film, true);
        EXPECT_EQ(quantize(onePass, settings.brightness), film.pixels());
    }
}

TEST_F(FilmTest, EveryRouteInGivesTheImageOfTheSameSamples) {
    for (const ChunkCoding coding : {ChunkCoding::Plain, ChunkCoding::Set}) {
        const CloudFile& f = file(coding);
        const PointCloud cloud = f.prefix(kAllSamples);
        const Camera camera = cameraFor(f.header, size_);
        for (const RenderMode mode : kModes) {
            SCOPED_TRACE(renderModeName(mode) + (coding == ChunkCoding::Set ? " set" : " plain"));
            const FilmSettings settings = settingsFor(mode, size_);
            Film onePass(f.header, settings), chunks(f.header, settings),
                decoded(f.header, settings), inRanges(f.header, settings);
            onePass.addSamples(cloud, 0, cloud.size(), camera);
            chunks.addChunks(f.chunks, camera);
            const ChunkDecoder decoder(f.header);
            DecodedChunk chunk;
            for (const ChunkBytes& c : f.chunks) {
                decoder.decode(c.bytes, c.index, chunk);
                decoded.add(chunk, camera);
            }
            for (uint64_t first = 0; first < cloud.size(); first += 30000)
                inRanges.addSamples(cloud, first, first + 30000, camera);
            EXPECT_EQ(onePass.samples(), f.header.sampleCount);
            expectSameImage(chunks, onePass, false);
            expectSameImage(decoded, chunks, true);
            expectSameImage(inRanges, onePass, false);
        }
    }
}

TEST_F(FilmTest, AChunksFirstSamplesAreThoseOfTheCloudReadUpToThem) {
    for (const ChunkCoding coding : {ChunkCoding::Plain, ChunkCoding::Set}) {
        const CloudFile& f = file(coding);
        const Camera camera = cameraFor(f.header, size_);
        // Chunk 3 is the first 16K chunk: 4K + 8K + 16K come before it.
        const uint64_t before = firstSampleOfChunk(f.header, 3);
        ASSERT_EQ(before, 28672u);
        for (const uint32_t m : {1u, 777u, 16383u}) {
            const PointCloud prefix = f.prefix(before + m);
            ASSERT_EQ(prefix.size(), before + m);
            for (const RenderMode mode : kModes) {
                SCOPED_TRACE(renderModeName(mode) + " m = " + std::to_string(m) +
                             (coding == ChunkCoding::Set ? " set" : " plain"));
                const FilmSettings settings = settingsFor(mode, size_);
                Film streamed(f.header, settings), read(f.header, settings);
                streamed.addChunks(std::span(f.chunks).first(3), camera);
                streamed.addChunkPrefix(f.chunks[3], m, camera);
                // The prefix's samples one chunk at a time, as streamed.
                read.addSamples(prefix, 0, before, camera);
                read.addSamples(prefix, before, before + m, camera);
                expectSameImage(streamed, read, false);
                if (mode == RenderMode::XRay) continue;
                // The partial chunk alone, against the same samples of the
                // read cloud: the same bits.
                Film tail(f.header, settings), readTail(f.header, settings);
                tail.addChunkPrefix(f.chunks[3], m, camera);
                readTail.addSamples(prefix, before, before + m, camera);
                expectSameImage(tail, readTail, true);
            }
        }
        Film film(f.header, settingsFor(RenderMode::XRay, size_));
        EXPECT_THROW(film.addChunkPrefix(f.chunks[3], 16385, camera), ArgumentError);
    }
}

TEST_F(FilmTest, AnXRayFilmIsLeftAsItWasByABadChunk) {
    const CloudFile& f = *set_;
    std::vector<uint8_t> bad(f.chunks[2].bytes.begin(), f.chunks[2].bytes.end());
    bad[40] ^= 0x10;
    std::vector<ChunkBytes> chunks(f.chunks.begin(), f.chunks.begin() + 2);
    chunks.push_back({bad, 2});
    const Camera camera = cameraFor(f.header, size_);
    Film film(f.header, settingsFor(RenderMode::XRay, size_));
    film.addChunks(std::span(f.chunks).first(1), camera);
    const std::vector<uint8_t> before = film.pixels();
    EXPECT_THROW(film.addChunks(chunks, camera), CloudError);
    EXPECT_EQ(film.samples(), 4096u);
    EXPECT_EQ(film.pixels(), before);
}

TEST_F(FilmTest, AShadedFilmNeedsACloudWithNormals) {
    CloudHeader header = plain_->header;
    header.attributes.clear();
    try {
        Film film(header, settingsFor(RenderMode::Shaded, size_), "ask for them");
        FAIL() << "a shaded film of a cloud without normals";
    } catch (const ArgumentError& e) {
        EXPECT_EQ(std::string(e.what()), "cloud " + header.contentHash() +
                                             " has no normals, which a shaded image needs: "
                                             "ask for them");
    }
    // Depth-cued and X-ray films need none.
    EXPECT_NO_THROW(Film(header, settingsFor(RenderMode::Depth, size_)));
    EXPECT_NO_THROW(Film(header, settingsFor(RenderMode::XRay, size_)));
    FilmSettings dark = settingsFor(RenderMode::XRay, size_);
    dark.brightness = 0.0;
    EXPECT_THROW(Film(header, dark), ArgumentError);
}

TEST_F(FilmTest, HandsOverWeightsAndTakesOnlyThoseOfItsShape) {
    const PointCloud cloud = plain_->prefix(50000);
    const Camera camera = cameraFor(cloud.header(), size_);
    const FilmSettings shaded = settingsFor(RenderMode::Shaded, size_);
    Film film(cloud.header(), shaded);
    film.addSamples(cloud, 0, cloud.size(), camera);
    const std::vector<uint8_t> pixels = film.pixels();
    const Film again(cloud.header(), shaded, std::move(film).takeWeights());
    EXPECT_EQ(again.pixels(), pixels);
    EXPECT_EQ(again.samples(), 50000u);

    EXPECT_THROW(
        Film(cloud.header(), settingsFor(RenderMode::Depth, size_), WeightedAccumulator(size_, 3)),
        ArgumentError);
    EXPECT_THROW(Film(cloud.header(), shaded, WeightedAccumulator({48, 41}, 3)), ArgumentError);
    EXPECT_THROW(
        Film(cloud.header(), settingsFor(RenderMode::XRay, size_), WeightedAccumulator(size_, 1)),
        ArgumentError);
    EXPECT_THROW(Film(cloud.header(), settingsFor(RenderMode::XRay, size_)).takeWeights(),
                 ArgumentError);
}

TEST_F(FilmTest, ResetEmptiesTheImage) {
    const PointCloud cloud = plain_->prefix(20000);
    const Camera camera = cameraFor(cloud.header(), size_);
    for (const RenderMode mode : kModes) {
        SCOPED_TRACE(renderModeName(mode));
        Film film(cloud.header(), settingsFor(mode, size_));
        film.addSamples(cloud, 0, cloud.size(), camera);
        film.reset();
        EXPECT_EQ(film.samples(), 0u);
        EXPECT_EQ(film.pixels(), std::vector<uint8_t>(size_t(size_.pixels() * film.channels())));
        EXPECT_TRUE(std::isinf(film.estimatedRmsGray()));
        const std::vector<double> errors = film.standardErrors();
        EXPECT_TRUE(std::all_of(errors.begin(), errors.end(), [](double e) { return e == 0.0; }));
    }
}

TEST_F(FilmTest, WritesAndEncodesItsPixelsAndIntensity) {
    const PointCloud cloud = plain_->prefix(80000);
    const Camera camera = cameraFor(cloud.header(), size_);
    const test::TempDir dir;
    for (const RenderMode mode : kModes) {
        SCOPED_TRACE(renderModeName(mode));
        Film film(cloud.header(), settingsFor(mode, size_));
        film.addSamples(cloud, 0, cloud.size(), camera);
        const std::string png = (dir / (renderModeName(mode) + ".png")).string();
        const std::string exr = (dir / (renderModeName(mode) + ".exr")).string();
        film.writePixels(png);
        film.writeIntensity(exr);
        const ImageData<uint8_t> read8 = readImage8(png);
        EXPECT_EQ(read8.size(), size_);
        EXPECT_EQ(read8.channels, film.channels());
        EXPECT_EQ(read8.data, film.pixels());
        const ImageData<float> readFloat = readImageFloat(exr);
        EXPECT_EQ(readFloat.channels, film.channels());
        EXPECT_EQ(readFloat.data, film.intensity());

        EXPECT_EQ(film.encode(ImageFormat::Png),
                  encodeImage8("png", film.pixels(), size_, film.channels()));
        EXPECT_EQ(film.encode(ImageFormat::Jpeg),
                  encodeImage8("jpg", film.pixels(), size_, film.channels()));
        EXPECT_EQ(film.encode(ImageFormat::Exr),
                  encodeImageFloat("exr", film.intensity(), size_, film.channels()));
    }
}

/// Over the pixels both images reach with at least 20 samples: the mean of
/// z^2, z = (I1 - I2) / sqrt(e1^2 + e2^2), which is about 1 when the
/// standard errors e are right.
double meanSquaredZ(const Film& a, const Film& b, size_t* pixels) {
    const std::vector<float> i1 = a.intensity(), i2 = b.intensity();
    const std::vector<double> e1 = a.standardErrors(), e2 = b.standardErrors();
    const auto counts = [](const Film& f, size_t p) {
        return f.counts() ? uint64_t(f.counts()->counts()[p]) : f.weights()->counts()[p];
    };
    const size_t channels = size_t(a.channels());
    double sum = 0.0;
    *pixels = 0;
    for (size_t i = 0; i < i1.size(); ++i) {
        if (counts(a, i / channels) < 20 || counts(b, i / channels) < 20) continue;
        const double d = double(i1[i]) - double(i2[i]);
        sum += d * d / (e1[i] * e1[i] + e2[i] * e2[i]);
        ++*pixels;
    }
    return sum / double(*pixels);
}

TEST(FilmErrors, StandardErrorsPredictHowTwoIndependentImagesDiffer) {
    // Two clouds of independent uniform samples (their own seeds) with
    // random normals: the shading weights within every pixel spread alike.
    const CloudHeader header =
        test::makeHeader(1000000, 65536, PositionEncoding::UNorm16, {kNormalAttribute});
    const PointCloud a = test::makeCloudFor(header, 21), b = test::makeCloudFor(header, 22);
    const ImageSize size{32, 32};
    const Camera camera = cameraFor(header, size, 2.0);  // the box fills the image
    for (const RenderMode mode : kModes) {
        SCOPED_TRACE(renderModeName(mode));
        const FilmSettings settings = settingsFor(mode, size);
        Film fa(header, settings), fb(header, settings);
        fa.addSamples(a, 0, a.size(), camera);
        fb.addSamples(b, 0, b.size(), camera);

        // The image's RMS estimate is the mean square of its standard errors.
        const std::vector<double> e = fa.standardErrors();
        double squares = 0.0;
        for (const double x : e) squares += x * x;
        const double rms =
            std::sqrt(squares / double(e.size())) * grayScale(size, settings.brightness);
        EXPECT_NEAR(rms, fa.estimatedRmsGray(), 1e-9 * rms);

        // Over n values, the mean of z^2 has a standard deviation of about
        // sqrt(2 / n): 0.044 for a channel of 32 x 32 pixels. The depth
        // cue's weights spread less in the pixels near the box's outline,
        // which the estimate gives the mean spread: there it errs high.
        size_t values = 0;
        const double z2 = meanSquaredZ(fa, fb, &values);
        EXPECT_GT(values, 1000u * size_t(fa.channels()));
        EXPECT_GT(z2, mode == RenderMode::Depth ? 0.7 : 0.85);
        EXPECT_LT(z2, 1.15);
    }
}

}  // namespace
}  // namespace mcvr
