// The coarse-grid section's two encodings: the shuffled one ("CRS2", what
// new files write) and the plain one ("CRSE", what older files hold) both
// give back the knots bit for bit, on the grids of real volumes, and a file
// of either encoding reads.

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <sstream>

#include "core/cloud/cloud_format.h"
#include "core/cloud/cloud_reader.h"
#include "core/cloud/cloud_writer.h"
#include "core/cloud/coarse_section.h"
#include "core/sampling/residual_preprocess.h"
#include "core/util/error.h"
#include "core/volume_io/open_volume.h"
#include "tests/support/test_volumes.h"

namespace mcvr {
namespace {

CloudHeader residualHeader(const VolumeInfo& volume, int factor) {
    CloudHeader h;
    h.formatVersion = 3;
    h.volume = volume;
    h.residual = ResidualFields{};
    h.residual->factor = factor;
    return h;
}

std::vector<uint32_t> bitsOf(const std::vector<float>& values) {
    std::vector<uint32_t> bits(values.size());
    std::memcpy(bits.data(), values.data(), values.size() * sizeof(float));
    return bits;
}

CoarseGrid decode(const std::vector<uint8_t>& section, const CloudHeader& h) {
    std::istringstream in(std::string(section.begin(), section.end()));
    return readCoarseSection(in, h, "the test section");
}

// Both encodings round-trip the grid's bits, and the shuffled one is the
// smaller on a CT volume's grid.
void expectExactRoundTrips(const std::filesystem::path& file) {
    if (!std::filesystem::exists(file)) GTEST_SKIP() << file << " is absent";
    const auto source = openVolume(file);
    for (int k : {2, 4}) {
        const CoarseGrid grid = fitCoarseGrid(*source, k, CoarseFit::TentMean);
        const CloudHeader h = residualHeader(source->info(), k);
        const auto shuffled = encodeCoarseSection(h, grid);
        const auto plain = encodeCoarseSection(h, grid, CoarseEncoding::Plain);
        EXPECT_EQ(loadLE32(shuffled.data()), kCoarseShuffledMagic);
        EXPECT_EQ(loadLE32(plain.data()), kCoarseMagic);
        EXPECT_EQ(bitsOf(decode(shuffled, h).values), bitsOf(grid.values)) << file << " K " << k;
        EXPECT_EQ(bitsOf(decode(plain, h).values), bitsOf(grid.values)) << file << " K " << k;
        EXPECT_LT(double(shuffled.size()), 0.9 * double(plain.size())) << file << " K " << k;
        EXPECT_EQ(recodeCoarseSection(h, shuffled, CoarseEncoding::Plain), plain);
        EXPECT_EQ(recodeCoarseSection(h, plain, CoarseEncoding::Shuffled), shuffled);
        EXPECT_EQ(recodeCoarseSection(h, plain, CoarseEncoding::Plain), plain);
    }
}

TEST(CoarseSection, RoundTripsTheEnginesGridExactly) {
    expectExactRoundTrips(std::filesystem::path(MCVR_SOURCE_DIR) / "data/engine.nhdr");
}

TEST(CoarseSection, RoundTripsTheFootsGridExactly) {
    expectExactRoundTrips(std::filesystem::path(MCVR_SHARED_DATA) / "foot.nhdr");
}

TEST(CoarseSection, RoundTripsTheCtHeadsGridExactly) {
    expectExactRoundTrips(std::filesystem::path(MCVR_SHARED_DATA) / "cthead.nhdr");
}

TEST(CoarseSection, RecodingRefusesWhatIsNoSection) {
    const CloudHeader h = residualHeader(test::makeLumpyVolume(9, 8, 7)->info(), 2);
    const std::vector<uint8_t> tooShort{'C', 'R'};
    EXPECT_THROW(recodeCoarseSection(h, tooShort, CoarseEncoding::Plain), CloudError);
    const std::vector<uint8_t> otherMagic{'C', 'R', 'S', '9', 0, 0, 0, 0, 0, 0, 0, 0};
    EXPECT_THROW(recodeCoarseSection(h, otherMagic, CoarseEncoding::Plain), CloudError);
}

// A file written before the shuffled encoding: the same header and chunks
// around a plain section.
TEST(CoarseSection, FilesOfThePlainEncodingStillRead) {
    const auto volume = test::makeLumpyVolume(14, 12, 10);
    PreprocessOptions o;
    o.samples = 20000;
    o.chunkSamples = 4096;
    o.coding = ChunkCoding::Set;
    const ResidualCloud rc = preprocessResidual(*volume, o, 2);
    std::ostringstream out;
    writeCloud(out, rc.cloud, {}, &rc.coarse);
    const std::string now = out.str();
    const CloudHeader& h = rc.cloud.header();
    const size_t start = encodeFileHeader(h).size();
    const auto shuffled = encodeCoarseSection(h, rc.coarse);
    ASSERT_EQ(now.substr(start, shuffled.size()), std::string(shuffled.begin(), shuffled.end()));
    const auto plain = encodeCoarseSection(h, rc.coarse, CoarseEncoding::Plain);
    const std::string old = now.substr(0, start) + std::string(plain.begin(), plain.end()) +
                            now.substr(start + shuffled.size());
    std::istringstream in(old);
    CloudReader reader(in, "old.mcpc");
    ASSERT_TRUE(reader.coarse().has_value());
    EXPECT_EQ(bitsOf(reader.coarse()->values), bitsOf(rc.coarse.values));
    EXPECT_EQ(readCloud(reader).size(), rc.cloud.size());
}

}  // namespace
}  // namespace mcvr
