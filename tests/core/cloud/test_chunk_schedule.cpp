// Chunk schedules: where chunks start and end for equal and scheduled sizes,
// and the command-line spellings of a schedule.

#include <gtest/gtest.h>

#include <random>

#include "core/cloud/chunk_schedule.h"
#include "core/util/error.h"
#include "tests/core/cloud/cloud_fixtures.h"

namespace mcvr {
namespace {

CloudHeader scheduled(uint64_t samples, std::vector<uint32_t> schedule, uint32_t chunkSamples) {
    CloudHeader h = test::makeHeader(samples, chunkSamples);
    h.chunkSchedule = std::move(schedule);
    h.formatVersion = requiredFormatVersion(h);
    return h;
}

// Every function agrees with a walk over the chunks one sample at a time.
void expectConsistent(const CloudHeader& h) {
    SCOPED_TRACE((ChunkSizes{h.chunkSchedule, h.chunkSamples}.toString() + " over " +
                  std::to_string(h.sampleCount) + " samples"));
    const uint64_t chunks = chunkCount(h);
    uint64_t first = 0;
    for (uint64_t c = 0; c < chunks; ++c) {
        ASSERT_EQ(firstSampleOfChunk(h, c), first) << "chunk " << c;
        const uint32_t n = chunkSampleCount(h, c);
        const uint32_t planned = c < h.chunkSchedule.size() ? h.chunkSchedule[c] : h.chunkSamples;
        ASSERT_GE(n, 1u);
        if (c + 1 < chunks) {
            EXPECT_EQ(n, planned) << "chunk " << c;
        }
        EXPECT_LE(n, planned) << "chunk " << c;
        for (uint64_t s : {first, first + n / 2, first + n - 1}) EXPECT_EQ(chunkOfSample(h, s), c);
        first += n;
    }
    EXPECT_EQ(first, h.sampleCount);
    EXPECT_EQ(firstSampleOfChunk(h, chunks), h.sampleCount);
    EXPECT_EQ(firstSampleOfChunk(h, chunks + 1000), h.sampleCount);
    EXPECT_EQ(chunkOfSample(h, h.sampleCount), chunks);
}

TEST(ChunkSchedule, EqualChunksAreTheVersionOneLayout) {
    const CloudHeader h = test::makeHeader(95, 10);
    EXPECT_EQ(chunkCount(h), 10u);
    EXPECT_EQ(chunkSampleCount(h, 9), 5u);
    EXPECT_EQ(firstSampleOfChunk(h, 3), 30u);
    EXPECT_EQ(chunkOfSample(h, 29), 2u);
    expectConsistent(h);
    expectConsistent(test::makeHeader(0, 10));
    expectConsistent(test::makeHeader(100, 10));
}

TEST(ChunkSchedule, ScheduledChunksComeFirst) {
    const CloudHeader h = scheduled(100, {3, 6, 12}, 20);
    // 3, 6, 12, then 20, 20, 20 and the remaining 19.
    EXPECT_EQ(chunkCount(h), 7u);
    EXPECT_EQ(firstSampleOfChunk(h, 3), 21u);
    EXPECT_EQ(chunkSampleCount(h, 6), 19u);
    expectConsistent(h);
    // A cloud that ends inside the schedule.
    const CloudHeader shortCloud = scheduled(7, {3, 6, 12}, 20);
    EXPECT_EQ(chunkCount(shortCloud), 2u);
    EXPECT_EQ(chunkSampleCount(shortCloud, 1), 4u);
    expectConsistent(shortCloud);
    expectConsistent(scheduled(0, {3, 6}, 20));
    expectConsistent(scheduled(9, {3, 6}, 20));
}

TEST(ChunkSchedule, RandomSchedulesAreConsistent) {
    std::mt19937_64 rng(5);
    for (int trial = 0; trial < 200; ++trial) {
        const uint32_t cap = 1 + uint32_t(rng() % 50);
        std::vector<uint32_t> schedule(rng() % 6);
        for (uint32_t& n : schedule) n = 1 + uint32_t(rng() % cap);
        expectConsistent(scheduled(rng() % 400, schedule, cap));
    }
}

TEST(ChunkSchedule, HugeCloudsDoNotOverflow) {
    const CloudHeader h = scheduled(uint64_t(1) << 48, {1}, 1);
    EXPECT_EQ(chunkCount(h), uint64_t(1) << 48);
    EXPECT_EQ(firstSampleOfChunk(h, UINT64_MAX), h.sampleCount);
    EXPECT_EQ(chunkOfSample(h, h.sampleCount - 1), chunkCount(h) - 1);
}

TEST(ChunkSizes, ParsesTheThreeSpellings) {
    const ChunkSizes equal = ChunkSizes::parse("64K", "--chunk-schedule");
    EXPECT_TRUE(equal.schedule.empty());
    EXPECT_EQ(equal.chunkSamples, 65536u);
    const ChunkSizes doubling = ChunkSizes::parse("4K..64K", "--chunk-schedule");
    EXPECT_EQ(doubling.schedule, (std::vector<uint32_t>{4096, 8192, 16384, 32768}));
    EXPECT_EQ(doubling.chunkSamples, 65536u);
    const ChunkSizes listed = ChunkSizes::parse("1000,4K,1M", "--chunk-schedule");
    EXPECT_EQ(listed.schedule, (std::vector<uint32_t>{1000, 4096}));
    EXPECT_EQ(listed.chunkSamples, 1u << 20);
    EXPECT_EQ(ChunkSizes::parse("3K..64K", "x").schedule.back(), 48u << 10);
    for (const char* text : {"64K", "4K..64K", "1000,4K,1M", "3K..64K", "5,5,5", "64K..64K"})
        EXPECT_EQ(ChunkSizes::parse(ChunkSizes::parse(text, "x").toString(), "x").schedule,
                  ChunkSizes::parse(text, "x").schedule)
            << text;
    EXPECT_EQ(doubling.toString(), "4K..64K");
    EXPECT_EQ(listed.toString(), "1000,4K,1M");
}

TEST(ChunkSizes, RejectsWhatNoHeaderHolds) {
    for (const char* text :
         {"", "0", "64K..4K", "4K,,64K", "128K,64K", "32M", "1..32M", "x..4K", "4K.."}) {
        try {
            (void)ChunkSizes::parse(text, "--chunk-schedule");
            ADD_FAILURE() << "accepted '" << text << "'";
        } catch (const ArgumentError& e) {
            EXPECT_NE(std::string(e.what()).find("--chunk-schedule"), std::string::npos)
                << e.what();
        }
    }
    std::string many;
    for (int i = 0; i < 70; ++i) many += "1,";
    EXPECT_THROW((void)ChunkSizes::parse(many + "1", "x"), ArgumentError);
}

}  // namespace
}  // namespace mcvr
