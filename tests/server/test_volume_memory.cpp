// Volumes held in memory for builds (--volume-memory-mb): a volume is read
// from its files once, and every cloud of it after that, whatever its
// density mapping, is sampled from memory into the same bytes a server
// without the memory writes; a volume larger than the budget is read from
// its files each time, a rewritten one is read again, and negative values
// without a mapping are refused as the files' reader refuses them.

#include "tests/server/server_fixture.h"

namespace mcvr::test {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

std::string cloudQuery(const std::string& volume, const std::string& mapping) {
    return "/api/v1/volumes/" + volume + "/cloud?samples=20000&coding=plain" +
           (mapping.empty() ? "" : "&" + mapping);
}

const std::vector<std::string> kMappings{"", "window=5,40", "window=10,30", "window=1,50"};

class VolumeMemoryTest : public ServerFixture {
  protected:
    void startWithBudget(uint64_t bytes) {
        server::HttpServerLimits limits = testLimits();
        limits.volumeMemoryBytes = bytes;
        startServer(limits);
    }
    /// The cloud of `mapping`, built; its file's bytes.
    std::string build(const std::string& mapping, const std::string& volume = "blob") {
        const json j = waitForCloud(cloudQuery(volume, mapping));
        EXPECT_EQ(j.value("state", ""), "ready") << mapping << ": " << j.dump();
        return fileContents(cacheDir / "clouds" / (j.value("hash", "") + ".mcpc"));
    }
    double reads() { return metric("mcvr_volume_memory_total{event=\"read\"}"); }
    double hits() { return metric("mcvr_volume_memory_total{event=\"hit\"}"); }
};

TEST_F(VolumeMemoryTest, EveryMappingOfAHeldVolumeIsSampledFromMemoryIntoTheSameBytes) {
    startWithBudget(uint64_t(64) << 20);
    std::vector<std::string> held;
    for (const std::string& m : kMappings) held.push_back(build(m));
    EXPECT_EQ(reads(), 1);
    EXPECT_GE(hits(), double(kMappings.size() - 1));
    EXPECT_EQ(metric("mcvr_volume_memory_volumes"), 1);
    EXPECT_EQ(metric("mcvr_volume_memory_bytes{kind=\"held\"}"), 12.0 * 12 * 12 * 4);

    server->stop();
    TempDir other;
    cacheDir = other.path();
    startWithBudget(0);
    for (size_t i = 0; i < kMappings.size(); ++i) {
        ASSERT_FALSE(held[i].empty()) << kMappings[i];
        EXPECT_EQ(build(kMappings[i]), held[i]) << kMappings[i];
    }
    EXPECT_EQ(reads(), 0);
    EXPECT_EQ(metric("mcvr_volume_memory_volumes"), 0);
}

TEST_F(VolumeMemoryTest, AVolumeLargerThanTheBudgetIsReadFromItsFiles) {
    startWithBudget(1024);  // blob's 12^3 floats take 6912 bytes
    for (const std::string& m : kMappings) EXPECT_FALSE(build(m).empty()) << m;
    EXPECT_EQ(reads(), 0);
    EXPECT_EQ(hits(), 0);
}

TEST_F(VolumeMemoryTest, TheLeastRecentlyUsedVolumeMakesRoom) {
    startWithBudget(8000);  // room for blob (6912 bytes) or cube (2048), not both
    build("window=5,40");
    build("window=5,40", "cube");
    EXPECT_EQ(metric("mcvr_volume_memory_volumes"), 1);
    EXPECT_EQ(metric("mcvr_volume_memory_bytes{kind=\"held\"}"), 8.0 * 8 * 8 * 4);
    build("window=10,30");
    EXPECT_EQ(reads(), 3);
}

TEST_F(VolumeMemoryTest, ARewrittenVolumeIsReadAgain) {
    startWithBudget(uint64_t(64) << 20);
    const std::string before = build("window=5,40");
    std::this_thread::sleep_for(std::chrono::milliseconds(1100));  // a new mtime second
    std::vector<double> v(12 * 12 * 12, 7.0);
    v[100] = 45.0;
    writeFile(dataDir / "blob.raw", encodeSamples(v, ScalarType::UInt8));
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    std::string after = build("window=5,40");
    while (after == before && std::chrono::steady_clock::now() < deadline) {
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
        after = build("window=5,40");
    }
    EXPECT_NE(after, before);
    EXPECT_EQ(reads(), 2);
}

TEST_F(VolumeMemoryTest, NegativeValuesWithoutAMappingAreRefusedAsTheFilesReaderRefusesThem) {
    std::vector<double> v(6 * 6 * 6, 100.0);
    v[7] = -3.0;
    writeFile(dataDir / "signed.raw", encodeSamples(v, ScalarType::Int16));
    writeFile(dataDir / "signed.nhdr",
              "NRRD0004\ntype: short\ndimension: 3\nsizes: 6 6 6\nendian: little\n"
              "encoding: raw\ndata file: signed.raw\n");
    std::string refusals[2];
    for (const uint64_t budget : {uint64_t(0), uint64_t(64) << 20}) {
        if (server) server->stop();
        TempDir other;
        cacheDir = other.path();
        startWithBudget(budget);
        EXPECT_FALSE(build("window=0,100", "signed").empty());
        HttpReply r = get(cloudQuery("signed", ""));
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
        while (r.status == 202 && std::chrono::steady_clock::now() < deadline) {
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
            r = get(cloudQuery("signed", ""));
        }
        EXPECT_EQ(r.status, 500) << r.body;
        refusals[budget ? 1 : 0] = json::parse(r.body)["error"].value("message", "");
    }
    EXPECT_NE(refusals[0].find("-3"), std::string::npos) << refusals[0];
    EXPECT_EQ(refusals[1], refusals[0]);
}

}  // namespace
}  // namespace mcvr::test
