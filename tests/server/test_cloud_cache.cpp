// The cloud cache through the HTTP API: a first request starts one job that
// every client shares, the cloud's bytes with Range, ETag and 304, a
// corrupted entry rebuilt rather than served, clouds made ahead used as
// they are, the lock file that keeps replicas from building twice, and the
// bounded job queue.

#include <fstream>
#include <sstream>

#include "core/cloud/cloud_reader.h"
#include "core/cloud/cloud_writer.h"
#include "core/sampling/residual_choice.h"
#include "core/sampling/residual_preprocess.h"
#include "core/volume/volume_hash.h"
#include "core/volume_io/open_volume.h"
#include "protocol/cloud_query.h"
#include "server/cache/cloud_identity.h"
#include "server/cache/file_lock.h"
#include "tests/server/error_reply.h"
#include "tests/server/server_fixture.h"

namespace mcvr::test {
namespace {

using nlohmann::json;

std::string fileBytes(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

/// Every chunk of `bytes` read back as a cloud; its content hash.
std::string checkedHash(const std::string& bytes) {
    std::istringstream in(bytes);
    CloudReader reader(in);
    while (reader.next()) {
    }
    EXPECT_FALSE(reader.truncated());
    EXPECT_EQ(reader.samplesRead(), reader.header().sampleCount);
    return reader.header().contentHash();
}

/// The content hash the server will give blob's cloud for `query`.
std::string expectedHash(const std::filesystem::path& header,
                         const std::map<std::string, std::string>& query) {
    auto volume = openVolume(header);
    const protocol::CloudParams p = protocol::parseCloudQuery(query, uint64_t(1) << 30);
    VolumeInfo info = volume->info();
    return server::cloudIdentity(info, hashVolume(*volume), server::preprocessOptions(p, info))
        .contentHash();
}

using CloudCacheTest = ServerFixture;

TEST_F(CloudCacheTest, FirstRequestBuildsThenServesTheCloud) {
    startServer();
    const std::string url = "/api/v1/volumes/blob/cloud?samples=20000&seed=3";
    const json first = getJson(url, 202);
    EXPECT_EQ(first["state"], "building");
    EXPECT_GE(first["progress"].get<double>(), 0.0);
    EXPECT_EQ(first["params"]["samples"], 20000);
    const json ready = waitForCloud(url);
    ASSERT_EQ(ready["state"], "ready");
    const std::string hash = ready["hash"];
    EXPECT_EQ(hash, expectedHash(dataDir / "blob.nhdr", {{"samples", "20000"}, {"seed", "3"}}));
    EXPECT_EQ(ready["url"], "/api/v1/clouds/" + hash);
    const auto cached = cacheDir / "clouds" / (hash + ".mcpc");
    ASSERT_TRUE(std::filesystem::exists(cached));
    EXPECT_EQ(ready["bytes"].get<uint64_t>(), std::filesystem::file_size(cached));

    const HttpReply r = get(ready["url"]);
    EXPECT_EQ(r.status, 200);
    EXPECT_EQ(r.body, fileBytes(cached));
    EXPECT_EQ(checkedHash(r.body), hash);
    EXPECT_EQ(r.header("etag"), "\"" + hash + "\"");
    EXPECT_NE(r.header("cache-control").find("public"), std::string::npos);
    EXPECT_NE(r.header("cache-control").find("immutable"), std::string::npos);
    EXPECT_EQ(r.header("accept-ranges"), "bytes");
    // The volume's hash is now known to its metadata, and kept for restarts.
    EXPECT_FALSE(getJson("/api/v1/volumes/blob", 200)["hash"].is_null());
    EXPECT_TRUE(std::filesystem::exists(cacheDir / "volume-hashes.json"));
    EXPECT_EQ(metric("mcvr_clouds_built_total"), 1);
    // build=0 only describes, and describes a ready cloud as ready.
    EXPECT_EQ(getJson(url + "&build=0", 200)["state"], "ready");
    EXPECT_EQ(getJson("/api/v1/volumes/blob/cloud?samples=20000&seed=4&build=0", 200)["state"],
              "missing");
}

TEST_F(CloudCacheTest, AResidualCloudIsBuiltWithItsCoarseGridAndFoundAgain) {
    startServer();
    const std::string url = "/api/v1/volumes/blob/cloud?samples=20000&seed=3&residual=2";
    const json ready = waitForCloud(url);
    ASSERT_EQ(ready["state"], "ready") << ready.dump();
    EXPECT_EQ(ready["params"]["residual"], 2);
    auto volume = openVolume(dataDir / "blob.nhdr");
    const protocol::CloudParams p =
        protocol::parseCloudQuery({{"samples", "20000"}, {"seed", "3"}}, uint64_t(1) << 30);
    const ResidualPlan plan =
        planResidual(*volume, server::preprocessOptions(p, volume->info()), 2);
    EXPECT_EQ(ready["hash"], plan.header.contentHash());
    const HttpReply r = get(ready["url"]);
    ASSERT_EQ(r.status, 200);
    std::istringstream in(r.body);
    CloudReader reader(in);
    ASSERT_TRUE(reader.coarse());
    EXPECT_EQ(reader.coarse()->values, plan.coarse.values);
    EXPECT_EQ(checkedHash(r.body), plan.header.contentHash());
    // Known by its parameters now: ready at once, not built again.
    EXPECT_EQ(getJson(url, 200)["hash"], plan.header.contentHash());
    EXPECT_EQ(getJson("/api/v1/volumes/blob/cloud?samples=20000&seed=3", 202)["state"], "building");
}

// residual=auto builds what chooseResidualFor chooses on the same volume:
// a residual cloud of a smooth volume, the plain cloud (the very cloud a
// request without residual gets) of one of isolated spikes.
TEST_F(CloudCacheTest, ResidualAutoBuildsTheCloudItMeasuresCheapest) {
    std::vector<double> smooth, spikes;
    for (int k = 0; k < 16; ++k)
        for (int j = 0; j < 16; ++j)
            for (int i = 0; i < 16; ++i) {
                smooth.push_back(100.0 + 60.0 * std::sin(0.3 * i) * std::cos(0.2 * j) + 2.0 * k);
                spikes.push_back(i % 5 == 2 && j % 7 == 3 && k % 6 == 1 ? 250.0 : 0.0);
            }
    for (const auto& [name, values] : {std::pair{"smooth", smooth}, std::pair{"spikes", spikes}}) {
        writeFile(dataDir / (std::string(name) + ".raw"), encodeSamples(values, ScalarType::UInt8));
        writeFile(dataDir / (std::string(name) + ".nhdr"),
                  std::string("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 16 16 16\n"
                              "encoding: raw\ndata file: ") +
                      name + ".raw\n");
    }
    startServer();
    for (const std::string name : {"smooth", "spikes"}) {
        const std::string url = "/api/v1/volumes/" + name + "/cloud?samples=20000&residual=auto";
        const json ready = waitForCloud(url);
        ASSERT_EQ(ready["state"], "ready") << ready.dump();
        EXPECT_EQ(ready["params"]["residual"], "auto");
        auto volume = openVolume(dataDir / (name + ".nhdr"));
        const protocol::CloudParams p =
            protocol::parseCloudQuery({{"samples", "20000"}}, uint64_t(1) << 30);
        const ResidualChoice choice =
            chooseResidualFor(*volume, server::preprocessOptions(p, volume->info()), std::nullopt);
        std::istringstream in(get(ready["url"]).body);
        CloudReader reader(in);
        if (name == "smooth") {
            ASSERT_TRUE(choice.plan) << describeCandidate(choice.best());
            EXPECT_EQ(ready["hash"], choice.plan->header.contentHash());
            ASSERT_TRUE(reader.header().residual);
            EXPECT_EQ(reader.header().residual->factor, choice.best().factor);
        } else {
            EXPECT_FALSE(choice.plan) << describeCandidate(choice.best());
            EXPECT_FALSE(reader.header().residual);
            EXPECT_EQ(waitForCloud("/api/v1/volumes/spikes/cloud?samples=20000")["hash"],
                      ready["hash"]);
        }
        EXPECT_EQ(getJson(url, 200)["hash"], ready["hash"]);  // known by its parameters now
    }
    EXPECT_TRUE(logHas("\"event\":\"residual_chosen\""));
}

// Planning reads a volume twice a factor: one the build reads from its
// files slab by slab (more than one 64 MiB slab of floats, none held in
// memory) gets the plain cloud from residual=auto without being planned,
// though a residual cloud would be cheaper; a small one is still planned.
TEST_F(CloudCacheTest, ResidualAutoGivesAVolumeReadInSlabsThePlainCloud) {
    const int n = 256, slices = 260;  // 68 MB of floats
    std::string bytes(size_t(n) * n * slices, '\0');
    for (int k = 0; k < slices; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i)
                bytes[(size_t(k) * n + j) * n + i] =
                    char(100 + 60 * std::sin(0.05 * i) * std::cos(0.04 * j) + 0.1 * k);
    writeFile(dataDir / "large.raw", bytes);
    writeFile(dataDir / "large.nhdr",
              "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 256 256 260\nencoding: raw\n"
              "data file: large.raw\n");
    server::HttpServerLimits limits = testLimits();
    limits.volumeMemoryBytes = 0;
    startServer(limits);
    const json ready = waitForCloud("/api/v1/volumes/large/cloud?samples=20000&residual=auto");
    ASSERT_EQ(ready["state"], "ready") << ready.dump();
    std::istringstream in(get(ready["url"]).body);
    EXPECT_FALSE(CloudReader(in).header().residual);
    EXPECT_EQ(waitForCloud("/api/v1/volumes/large/cloud?samples=20000")["hash"], ready["hash"]);
    EXPECT_TRUE(logHas("\"reason\":\"read_in_slabs\""));

    // The small one's choice is measured: its event says the bytes it weighed.
    ASSERT_EQ(waitForCloud("/api/v1/volumes/blob/cloud?samples=20000&residual=auto")["state"],
              "ready");
    std::lock_guard lock(logMutex);
    EXPECT_EQ(std::count_if(logLines.begin(), logLines.end(),
                            [](const std::string& l) {
                                return l.find("residual_chosen") != std::string::npos &&
                                       l.find("blob") != std::string::npos &&
                                       l.find("\"bytes\"") != std::string::npos;
                            }),
              1);
}

TEST_F(CloudCacheTest, RangesEtagsAndHead) {
    startServer();
    const json ready = waitForCloud("/api/v1/volumes/cube/cloud?samples=30000");
    const std::string url = ready["url"], hash = ready["hash"];
    const std::string whole = get(url).body;
    const uint64_t size = whole.size();
    ASSERT_GT(size, 1000u);
    struct Case {
        std::string range;
        uint64_t first, length;
    };
    for (const Case& c : {Case{"bytes=0-99", 0, 100}, Case{"bytes=100-", 100, size - 100},
                          Case{"bytes=-37", size - 37, 37},
                          Case{"bytes=500-999999999", 500, size - 500}, Case{"bytes=7-7", 7, 1}}) {
        const HttpReply r = get(url, {{"Range", c.range}});
        EXPECT_EQ(r.status, 206) << c.range;
        EXPECT_EQ(r.body, whole.substr(c.first, c.length)) << c.range;
        EXPECT_EQ(r.header("content-range"), "bytes " + std::to_string(c.first) + "-" +
                                                 std::to_string(c.first + c.length - 1) + "/" +
                                                 std::to_string(size));
        EXPECT_EQ(r.header("etag"), "\"" + hash + "\"");
    }
    const HttpReply past = get(url, {{"Range", "bytes=" + std::to_string(size) + "-"}});
    expectError(past, 416, "range_not_satisfiable");
    EXPECT_EQ(past.header("content-range"), "bytes */" + std::to_string(size));
    EXPECT_EQ(get(url, {{"Range", "bytes=0-1,5-6"}}).status, 200);  // several ranges: whole
    // If-Range with a stale validator sends the whole cloud.
    EXPECT_EQ(get(url, {{"Range", "bytes=0-9"}, {"If-Range", "\"stale\""}}).status, 200);
    EXPECT_EQ(get(url, {{"Range", "bytes=0-9"}, {"If-Range", "\"" + hash + "\""}}).status, 206);

    const HttpReply notModified = get(url, {{"If-None-Match", "\"" + hash + "\""}});
    EXPECT_EQ(notModified.status, 304);
    EXPECT_TRUE(notModified.body.empty());
    EXPECT_EQ(notModified.header("etag"), "\"" + hash + "\"");
    EXPECT_EQ(get(url, {{"If-None-Match", "\"other\""}}).status, 200);

    const HttpReply head = httpRequest(port, url, {}, bhttp::verb::head);
    EXPECT_EQ(head.status, 200);
    EXPECT_EQ(head.header("content-length"), std::to_string(size));
    EXPECT_TRUE(head.body.empty());
}

TEST_F(CloudCacheTest, ConcurrentRequestsShareOneJob) {
    startServer();
    const std::string url = "/api/v1/volumes/blob/cloud?samples=400000&method=hybrid";
    constexpr int kClients = 8;
    std::vector<std::thread> clients;
    std::vector<json> seen(kClients);
    std::vector<std::vector<double>> progress(kClients);
    for (int c = 0; c < kClients; ++c)
        clients.emplace_back([&, c] {
            for (;;) {
                const HttpReply r = httpGet(port, url);
                seen[size_t(c)] = json::parse(r.body);
                if (r.status != 202) return;
                progress[size_t(c)].push_back(seen[size_t(c)]["progress"]);
                std::this_thread::sleep_for(std::chrono::milliseconds(5));
            }
        });
    for (auto& t : clients) t.join();
    for (int c = 0; c < kClients; ++c) {
        ASSERT_EQ(seen[size_t(c)]["state"], "ready") << seen[size_t(c)].dump();
        EXPECT_EQ(seen[size_t(c)]["hash"], seen[0]["hash"]);
        // Each client saw the one job's progress grow, never fall.
        for (size_t i = 1; i < progress[size_t(c)].size(); ++i)
            EXPECT_GE(progress[size_t(c)][i], progress[size_t(c)][i - 1]);
    }
    EXPECT_EQ(metric("mcvr_cloud_jobs_total{outcome=\"started\"}"), 1);
    EXPECT_EQ(metric("mcvr_cloud_jobs_total{outcome=\"done\"}"), 1);
    EXPECT_EQ(metric("mcvr_clouds_built_total"), 1);
}

TEST_F(CloudCacheTest, CorruptEntryIsRebuiltNeverServed) {
    startServer();
    const std::string url = "/api/v1/volumes/cube/cloud?samples=30000";
    const json ready = waitForCloud(url);
    const std::string hash = ready["hash"];
    const auto path = cacheDir / "clouds" / (hash + ".mcpc");
    const std::string good = fileBytes(path);
    std::string bad = good;
    bad[bad.size() / 2] ^= 0x40;  // one bit in a chunk's positions: its CRC fails
    std::this_thread::sleep_for(std::chrono::milliseconds(20));  // a new modification time
    writeFile(path, bad);

    // The changed file is checked before it is served, fails, and is removed.
    HttpReply r = get(ready["url"]);
    EXPECT_NE(r.status, 200);
    EXPECT_NE(r.body, bad);
    // 503 (being checked) until the check has removed the file; then 404.
    int status = 0;
    for (int i = 0; i < 300 && (status = get(ready["url"]).status) == 503; ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    EXPECT_EQ(status, 404);
    EXPECT_FALSE(std::filesystem::exists(path));
    EXPECT_EQ(metric("mcvr_cloud_cache_corrupt_total"), 1);
    EXPECT_TRUE(logHas("\"cache_corrupt\""));

    // Asking for the cloud again builds it anew, with the same bytes.
    EXPECT_EQ(waitForCloud(url)["state"], "ready");
    r = get(ready["url"]);
    EXPECT_EQ(r.status, 200);
    EXPECT_EQ(r.body, good);
    EXPECT_EQ(metric("mcvr_clouds_built_total"), 2);
}

TEST_F(CloudCacheTest, CorruptEntryFoundByABuildIsRebuilt) {
    // A corrupt file already in the cache when the server starts.
    const std::map<std::string, std::string> q = {{"samples", "30000"}};
    const std::string hash = expectedHash(dataDir / "cube.nhdr", q);
    std::filesystem::create_directories(cacheDir / "clouds");
    writeFile(cacheDir / "clouds" / (hash + ".mcpc"), "MCPC but not really a cloud");
    startServer();
    const json ready = waitForCloud("/api/v1/volumes/cube/cloud?samples=30000");
    EXPECT_EQ(ready["hash"], hash);
    EXPECT_EQ(checkedHash(get(ready["url"]).body), hash);
    EXPECT_EQ(metric("mcvr_cloud_cache_corrupt_total"), 1);
    EXPECT_EQ(metric("mcvr_clouds_built_total"), 1);
}

TEST_F(CloudCacheTest, CloudsMadeAheadAreUsed) {
    // What `mcvr-server preprocess blob.nhdr --chunk-schedule 4K..16K -o
    // CACHE/anything.mcpc` writes: set-coded at 1/4 voxel in chunks of 4K
    // doubling to 16K, the server's default layout.
    auto volume = openVolume(dataDir / "blob.nhdr");
    PreprocessOptions o;
    const ChunkSizes sizes = ChunkSizes::parse("4K..16K", "--chunk-schedule");
    o.coding = ChunkCoding::Set;
    o.chunkSchedule = sizes.schedule;
    o.chunkSamples = sizes.chunkSamples;
    o.samples = 25000;
    o.seed = 11;
    saveCloud(cacheDir / "made-ahead.mcpc", preprocess(*volume, o));
    std::filesystem::create_directories(dataDir / "clouds");
    o.seed = 12;
    saveCloud(dataDir / "clouds" / "next-to-volume.mcpc", preprocess(*volume, o));
    startServer();
    for (const char* seed : {"11", "12"}) {
        const json ready =
            waitForCloud(std::string("/api/v1/volumes/blob/cloud?samples=25000&seed=") + seed);
        ASSERT_EQ(ready["state"], "ready");
        const auto file = std::string(seed) == "11" ? cacheDir / "made-ahead.mcpc"
                                                    : dataDir / "clouds" / "next-to-volume.mcpc";
        EXPECT_EQ(get(ready["url"]).body, fileBytes(file)) << seed;
    }
    EXPECT_EQ(metric("mcvr_clouds_built_total"), 0);
}

TEST_F(CloudCacheTest, ACloudFromAnOlderSamplerIsDrawnAgain) {
    // A cloud made by a build that did not record its sampler's revision:
    // the samplers may have changed since, so its id is not the one asked for.
    auto volume = openVolume(dataDir / "blob.nhdr");
    PreprocessOptions o;
    o.samples = 20000;
    o.seed = 13;
    PointCloud older = preprocess(*volume, o);
    older.header().samplerRevision = 0;
    saveCloud(cacheDir / "older.mcpc", older);
    startServer();
    const json ready = waitForCloud("/api/v1/volumes/blob/cloud?samples=20000&seed=13");
    ASSERT_EQ(ready["state"], "ready");
    EXPECT_NE(ready["hash"], older.header().contentHash());
    std::istringstream in(get(ready["url"]).body);
    EXPECT_EQ(CloudReader(in).header().samplerRevision, kSamplerRevision);
    EXPECT_EQ(metric("mcvr_clouds_built_total"), 1);
}

TEST_F(CloudCacheTest, ALockHeldByAnotherReplicaMakesTheServerWaitAndUseItsCloud) {
    const std::map<std::string, std::string> q = {{"samples", "20000"}, {"seed", "9"}};
    const std::string hash = expectedHash(dataDir / "blob.nhdr", q);
    std::filesystem::create_directories(cacheDir / "locks");
    auto replica = server::FileLock::tryLock(cacheDir / "locks" / (hash + ".lock"));
    ASSERT_TRUE(replica);
    startServer();
    const std::string url = "/api/v1/volumes/blob/cloud?samples=20000&seed=9";
    getJson(url, 202);
    json s;
    for (int i = 0; i < 500; ++i) {  // the job hashes the volume, then waits for the lock
        s = getJson(url, 202);
        if (s.value("phase", "") == "lock") break;
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    ASSERT_EQ(s["phase"], "lock") << s.dump();
    EXPECT_EQ(s["hash"], hash);
    // The other replica finishes its build and lets go.
    auto volume = openVolume(dataDir / "blob.nhdr");
    const PreprocessOptions o =
        server::preprocessOptions(protocol::parseCloudQuery(q, 1 << 20), volume->info());
    saveCloud(cacheDir / "clouds" / (hash + ".mcpc"), preprocess(*volume, o));
    replica.reset();
    EXPECT_EQ(waitForCloud(url)["state"], "ready");
    EXPECT_EQ(metric("mcvr_clouds_built_total"), 0);
    EXPECT_EQ(checkedHash(get("/api/v1/clouds/" + hash).body), hash);
}

TEST_F(CloudCacheTest, AFullJobQueueAnswers503) {
    server::HttpServerLimits limits = testLimits();
    limits.jobQueueLimit = 1;
    startServer(limits);
    // Hold the first job at its lock so that the worker stays busy.
    const std::map<std::string, std::string> q = {{"samples", "1000"}, {"seed", "1"}};
    auto held = server::FileLock::tryLock(cacheDir / "locks" /
                                          (expectedHash(dataDir / "blob.nhdr", q) + ".lock"));
    getJson("/api/v1/volumes/blob/cloud?samples=1000&seed=1", 202);  // runs, then waits
    for (int i = 0; i < 500 && metric("mcvr_cloud_jobs{state=\"running\"}") < 1; ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    getJson("/api/v1/volumes/blob/cloud?samples=1000&seed=2", 202);  // queued
    const HttpReply full = get("/api/v1/volumes/blob/cloud?samples=1000&seed=3");
    expectError(full, 503, "busy");
    EXPECT_EQ(full.header("retry-after"), "5");
    EXPECT_EQ(metric("mcvr_cloud_jobs_total{outcome=\"rejected\"}"), 1);
    EXPECT_EQ(metric("mcvr_cloud_jobs{state=\"queued\"}"), 1);
    held.reset();
    EXPECT_EQ(waitForCloud("/api/v1/volumes/blob/cloud?samples=1000&seed=2")["state"], "ready");
}

TEST_F(CloudCacheTest, AFailedBuildIsReportedAsAnError) {
    // Every sample zero: there is nothing to sample.
    writeFile(dataDir / "empty.raw", std::string(4 * 4 * 4, '\0'));
    writeFile(dataDir / "empty.nhdr",
              "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 4 4\n"
              "encoding: raw\ndata file: empty.raw\n");
    startServer();
    HttpReply r;
    for (int i = 0; i < 500; ++i) {
        r = get("/api/v1/volumes/empty/cloud?samples=1000");
        if (r.status != 202) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    expectError(r, 500, "build_failed", "zero");
    EXPECT_EQ(metric("mcvr_cloud_jobs_total{outcome=\"failed\"}"), 1);
}

}  // namespace
}  // namespace mcvr::test
