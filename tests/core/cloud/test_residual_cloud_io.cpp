// Residual cloud files: the coarse grid section round-trips with the
// header and the chunks, and a damaged or missing section is refused.

#include <gtest/gtest.h>

#include <sstream>

#include "core/cloud/chunk_file.h"
#include "core/cloud/cloud_format.h"
#include "core/cloud/cloud_reader.h"
#include "core/cloud/cloud_writer.h"
#include "core/sampling/residual_preprocess.h"
#include "core/util/error.h"
#include "tests/support/test_volumes.h"

namespace mcvr {
namespace {

ResidualCloud smallResidualCloud(ChunkCoding coding) {
    const auto volume = test::makeLumpyVolume(14, 12, 10);
    PreprocessOptions o;
    o.samples = 20000;
    o.chunkSamples = 4096;
    o.coding = coding;
    return preprocessResidual(*volume, o, 4);
}

std::string fileOf(const ResidualCloud& rc) {
    std::ostringstream out;
    writeCloud(out, rc.cloud, {}, &rc.coarse);
    return out.str();
}

TEST(ResidualCloudFile, RoundTripsHeaderGridAndSamples) {
    for (ChunkCoding coding : {ChunkCoding::Plain, ChunkCoding::Set}) {
        const ResidualCloud rc = smallResidualCloud(coding);
        std::istringstream in(fileOf(rc));
        CloudReader reader(in, "mem.mcpc");
        EXPECT_EQ(reader.header().residual, rc.cloud.header().residual);
        EXPECT_EQ(reader.header().contentHash(), rc.cloud.header().contentHash());
        ASSERT_TRUE(reader.coarse().has_value());
        EXPECT_EQ(reader.coarse()->values, rc.coarse.values);
        const PointCloud back = readCloud(reader);
        ASSERT_EQ(back.size(), rc.cloud.size());
        if (coding == ChunkCoding::Plain) {
            EXPECT_TRUE(std::equal(back.unorm16().begin(), back.unorm16().end(),
                                   rc.cloud.unorm16().begin()));
        }
    }
}

TEST(ResidualCloudFile, ChunkFileIndexesPastTheSection) {
    const ResidualCloud rc = smallResidualCloud(ChunkCoding::Set);
    const std::string bytes = fileOf(rc);
    const auto path = std::filesystem::temp_directory_path() / "residual_chunk_file_test.mcpc";
    saveCloud(path, rc.cloud, {}, &rc.coarse);
    ChunkFile file(path);
    EXPECT_EQ(file.chunkCount(), chunkCount(rc.cloud.header()));
    const std::vector<uint8_t> first = file.read(0, 1);
    EXPECT_EQ(loadLE32(first.data()), kChunkMagic);
    std::filesystem::remove(path);
}

std::string readError(const std::string& bytes) {
    std::istringstream in(bytes);
    try {
        CloudReader reader(in, "mem.mcpc");
        (void)readCloud(reader);
    } catch (const CloudError& e) {
        return e.what();
    }
    return "";
}

TEST(ResidualCloudFile, DamagedSectionsAreRefused) {
    const ResidualCloud rc = smallResidualCloud(ChunkCoding::Set);
    const std::string bytes = fileOf(rc);
    const size_t section = encodeFileHeader(rc.cloud.header()).size();
    std::string bad = bytes;
    bad[section + 10] = char(bad[section + 10] ^ 0x40);
    EXPECT_NE(readError(bad).find("CRC32C mismatch"), std::string::npos) << readError(bad);
    bad = bytes;
    bad[section] = 'X';
    EXPECT_NE(readError(bad).find("CRSE"), std::string::npos);
    bad = bytes;
    storeLE32(reinterpret_cast<uint8_t*>(&bad[section + 4]), 0x7fffffff);
    EXPECT_NE(readError(bad).find("at most"), std::string::npos);
    EXPECT_NE(readError(bytes.substr(0, section + 20)).find("truncated inside its coarse"),
              std::string::npos);
}

TEST(ResidualCloudFile, GridAndHeaderMustAgree) {
    const ResidualCloud rc = smallResidualCloud(ChunkCoding::Plain);
    std::ostringstream out;
    EXPECT_THROW(writeCloud(out, rc.cloud), CloudError);
    PointCloud plain(rc.cloud);
    plain.header().residual.reset();
    plain.header().formatVersion = 1;
    EXPECT_THROW(writeCloud(out, plain, {}, &rc.coarse), CloudError);
    CoarseGrid other = rc.coarse;
    other.values.pop_back();
    EXPECT_THROW(writeCloud(out, rc.cloud, {}, &other), CloudError);
}

}  // namespace
}  // namespace mcvr
