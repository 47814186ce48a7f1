// Version-2 files (set-coded chunks on a schedule) through in-memory
// streams and real files: round trips, the documented prefix subset, a cut
// at every byte, corrupted bytes, and version-1 files beside them.

#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "core/cloud/chunk_codec.h"
#include "core/cloud/cloud_format.h"
#include "core/cloud/cloud_reader.h"
#include "core/cloud/cloud_writer.h"
#include "core/cloud/set_chunk.h"
#include "core/util/error.h"
#include "tests/core/cloud/cloud_fixtures.h"

namespace mcvr {
namespace {

const std::vector<std::string> kAttributes = {"normal_oct32", "gradmag_f16"};

// Each sample's position and attribute bytes as one string.
std::vector<std::string> samplesOf(const PointCloud& c, uint64_t first, uint64_t count) {
    std::vector<std::string> out;
    for (uint64_t k = first; k < first + count; ++k) {
        std::string s(reinterpret_cast<const char*>(&c.unorm16()[size_t(3 * k)]), 6);
        for (size_t a = 0; a < c.attributeCount(); ++a) {
            const size_t w = size_t(c.attributeStride(a));
            s.append(reinterpret_cast<const char*>(c.attribute(a).data() + k * w), w);
        }
        out.push_back(std::move(s));
    }
    return out;
}

std::vector<std::string> sorted(std::vector<std::string> v) {
    std::sort(v.begin(), v.end());
    return v;
}

std::string readMessage(const std::string& bytes) {
    std::istringstream in(bytes);
    try {
        CloudReader reader(in, "v2.mcpc");
        (void)readCloud(reader);
    } catch (const CloudError& e) {
        return e.what();
    } catch (const std::bad_alloc&) {
        return "(bad_alloc)";
    }
    return "(no CloudError)";
}

class SetCloudFile : public ::testing::Test {
  protected:
    SetCloudFile() { snapToCells(cloud); }

    // 3, 6, then 10 each: chunks of 3, 6, 10, 10, 10, 1.
    PointCloud cloud = test::makeCloudFor(
        test::makeSetHeader(40, {3, 6}, 10, 0.25, PositionEncoding::UNorm16, kAttributes));
    std::string bytes = test::cloudBytes(cloud);
    size_t headerBytes = test::fileHeaderBytes(bytes);

    // Where each chunk starts in the file, and the end.
    std::vector<size_t> chunkStarts() const {
        std::vector<size_t> starts{headerBytes};
        for (uint64_t c = 0; c < chunkCount(cloud.header()); ++c)
            starts.push_back(
                starts.back() + kChunkPrefixBytes +
                loadLE32(reinterpret_cast<const uint8_t*>(bytes.data()) + starts.back() + 8) +
                kCrcBytes);
        return starts;
    }
};

TEST_F(SetCloudFile, ChunksFollowTheScheduleAndHoldTheSameSets) {
    std::istringstream in(bytes);
    CloudReader reader(in, "v2.mcpc");
    EXPECT_EQ(reader.header().formatVersion, 2);
    EXPECT_EQ(reader.header().contentHash(), cloud.header().contentHash());
    const std::vector<uint32_t> sizes = {3, 6, 10, 10, 10, 1};
    const std::vector<size_t> starts = chunkStarts();
    DecodedChunk chunk;
    for (size_t c = 0; c < sizes.size(); ++c) {
        ASSERT_TRUE(reader.next(chunk)) << c;
        ASSERT_EQ(chunk.count, sizes[c]);
        EXPECT_EQ(reader.lastChunkBytes(), starts[c + 1] - starts[c]);
        PointCloud one(cloud.header());
        one.resize(chunk.count);
        std::copy(chunk.unorm16.begin(), chunk.unorm16.end(), one.unorm16().begin());
        for (size_t a = 0; a < chunk.attributes.size(); ++a)
            std::copy(chunk.attributes[a].begin(), chunk.attributes[a].end(),
                      one.attribute(a).begin());
        EXPECT_EQ(sorted(samplesOf(one, 0, chunk.count)),
                  sorted(samplesOf(cloud, firstSampleOfChunk(cloud.header(), c), chunk.count)))
            << "chunk " << c;
    }
    EXPECT_FALSE(reader.next(chunk));
    EXPECT_EQ(starts.back(), bytes.size());
}

TEST_F(SetCloudFile, ReadCloudShufflesEachChunkAsDocumented) {
    const PointCloud read = readCloud(*std::make_unique<std::istringstream>(bytes));
    ASSERT_EQ(read.size(), 40u);
    const CloudHeader& h = cloud.header();
    std::istringstream in(bytes);
    CloudReader reader(in);
    DecodedChunk chunk;
    for (uint64_t c = 0; reader.next(chunk); ++c) {
        shuffleChunk(h, c, chunk, chunk.count);
        const uint64_t first = firstSampleOfChunk(h, c);
        EXPECT_TRUE(std::equal(chunk.unorm16.begin(), chunk.unorm16.end(),
                               read.unorm16().begin() + long(3 * first)))
            << "chunk " << c;
    }
    // Every prefix, also one that ends inside a chunk, is the same samples
    // whichever way it is read, and a subset of its chunks.
    for (uint64_t prefix : {1u, 3u, 7u, 9u, 25u, 39u}) {
        const PointCloud p = readCloud(*std::make_unique<std::istringstream>(bytes), prefix);
        ASSERT_EQ(p.size(), prefix);
        EXPECT_TRUE(std::equal(p.unorm16().begin(), p.unorm16().end(), read.unorm16().begin()));
        const uint64_t chunkIndex = chunkOfSample(h, prefix - 1);
        const uint64_t first = firstSampleOfChunk(h, chunkIndex);
        const auto part = sorted(samplesOf(p, first, prefix - first));
        const auto whole = sorted(samplesOf(cloud, first, chunkSampleCount(h, chunkIndex)));
        EXPECT_TRUE(std::includes(whole.begin(), whole.end(), part.begin(), part.end()))
            << "prefix " << prefix;
    }
}

TEST_F(SetCloudFile, SavedFilesReadBackFromDisk) {
    const auto dir =
        std::filesystem::temp_directory_path() / ("mcvr-setcode-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    const auto path = dir / "v2.mcpc";
    saveCloud(path, cloud);
    const PointCloud read = readCloud(path);
    EXPECT_EQ(std::filesystem::file_size(path), bytes.size());
    EXPECT_EQ(sorted(samplesOf(read, 0, 40)), sorted(samplesOf(cloud, 0, 40)));
    std::filesystem::remove_all(dir);
}

TEST_F(SetCloudFile, TruncationAtEveryByteKeepsTheWholeChunks) {
    const std::vector<size_t> starts = chunkStarts();
    const std::vector<uint64_t> firsts = {0, 3, 9, 19, 29, 39, 40};
    for (size_t cut = headerBytes; cut < bytes.size(); ++cut) {
        std::istringstream in(bytes.substr(0, cut));
        CloudReader reader(in, "cut.mcpc");
        std::string warning;
        const PointCloud read = readCloud(reader, kAllSamples, &warning);
        const size_t whole =
            size_t(std::upper_bound(starts.begin(), starts.end(), cut) - starts.begin()) - 1;
        ASSERT_EQ(read.size(), firsts[whole]) << "cut at " << cut;
        EXPECT_EQ(warning, "cut.mcpc is truncated: " + std::to_string(firsts[whole]) +
                               " of 40 samples readable");
    }
}

// Every byte is covered by a magic, a version check, a length check or a
// CRC: any change is a CloudError naming the input, never a crash.
TEST_F(SetCloudFile, EveryRandomMutationIsACloudError) {
    std::mt19937_64 rng(19);
    for (int trial = 0; trial < 3000; ++trial) {
        std::string bad = bytes;
        const int edits = 1 + int(rng() % 3);
        for (int e = 0; e < edits; ++e) {
            const size_t at = rng() % bad.size();
            bad[at] = static_cast<char>(bad[at] ^ (1 + rng() % 255));
        }
        if (bad == bytes) continue;
        const std::string message = readMessage(bad);
        ASSERT_EQ(message.rfind("v2.mcpc", 0), 0u) << "trial " << trial << ": " << message;
    }
}

TEST_F(SetCloudFile, ChunkCountsOffTheScheduleAreErrors) {
    // The second chunk claims 5 samples where the schedule says 6.
    std::string bad = bytes;
    const size_t at = chunkStarts()[1];
    test::putLE32(bad, at + 4, 5);
    const std::string message = readMessage(bad);
    EXPECT_NE(message.find("chunk 1: holds 5 samples; expected 6"), std::string::npos) << message;
    EXPECT_NE(message.find("chunks of 3, 6, then 10"), std::string::npos) << message;
}

TEST(SetCloudIo, VersionOneFilesStillRead) {
    // A version-1 file written by this build is byte for byte the format
    // older builds wrote, and reads as it did.
    const PointCloud v1 = test::makeCloud(25, 10, PositionEncoding::UNorm16, kAttributes);
    const std::string bytes = test::cloudBytes(v1);
    uint32_t version = 0;
    std::memcpy(&version, bytes.data() + 8, 4);
    EXPECT_EQ(version, 1u);
    EXPECT_EQ(bytes.find("chunkCoding"), std::string::npos);
    EXPECT_TRUE(test::sameSamples(readCloud(*std::make_unique<std::istringstream>(bytes)), v1));
    EXPECT_TRUE(test::sameSamples(readCloud(*std::make_unique<std::istringstream>(bytes), 17), [&] {
        PointCloud p = v1;
        p.resize(17);
        return p;
    }()));
}

TEST(SetCloudIo, SetCodedFilesComeCloseToTheEntropyOfTheirSets) {
    // Uniform samples over the frame's C = 64 x 32 x 32 cells: a chunk of n
    // is one of binom(n + C - 1, n) multisets, so no coder can store it in
    // fewer bits than log2 of that, and this one should need little more.
    PointCloud cloud = test::makeCloudFor(test::makeSetHeader(200000, {}, 65536, 0.25));
    snapToCells(cloud);
    const CloudHeader& h = cloud.header();
    const double cells = 65536;
    double boundBits = 0;
    for (uint64_t c = 0; c < chunkCount(h); ++c) {
        const double n = chunkSampleCount(h, c);
        boundBits +=
            (std::lgamma(n + cells) - std::lgamma(n + 1) - std::lgamma(cells)) / std::log(2.0);
    }
    const double fileBytes =
        double(test::cloudBytes(cloud).size() - test::fileHeaderBytes(test::cloudBytes(cloud)));
    const double perSample = fileBytes / 200000.0, bound = boundBits / 8 / 200000.0;
    EXPECT_GT(perSample, bound);
    EXPECT_LT(perSample, bound + 0.1) << perSample << " bytes a sample, bound " << bound;
}

}  // namespace
}  // namespace mcvr
