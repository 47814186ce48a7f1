// What a client may make the cloud cache keep: a disk budget over the
// clouds it builds, least recently used evicted first and never one in use
// (a reader that opened the file keeps reading it after an eviction), a
// refusal when a cloud cannot fit, and a count of the parameter sets
// clients may have built of one volume, over HTTP and the stream.

#include "server/cache/file_lock.h"
#include "tests/client/ws_test_client.h"
#include "tests/server/error_reply.h"
#include "tests/server/server_fixture.h"

namespace mcvr::test {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

std::string cloudQuery(int seed, uint64_t samples = 20000) {
    return "/api/v1/volumes/blob/cloud?samples=" + std::to_string(samples) +
           "&coding=plain&seed=" + std::to_string(seed);
}

class CacheBudgetTest : public ServerFixture {
  protected:
    /// Builds the cloud of `seed`; its hash.
    std::string build(int seed, uint64_t samples = 20000) {
        const json ready = waitForCloud(cloudQuery(seed, samples));
        return ready.value("hash", "");
    }
    /// Downloads the cloud `hash`, waiting while a restarted server checks it.
    HttpReply download(const std::string& hash) {
        HttpReply r = get("/api/v1/clouds/" + hash);
        for (int i = 0; i < 500 && r.status == 503; ++i) {
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
            r = get("/api/v1/clouds/" + hash);
        }
        return r;
    }
    fs::path cloudFile(const std::string& hash) { return cacheDir / "clouds" / (hash + ".mcpc"); }
    /// Restarts the server on the same folders with `limits`.
    void restart(server::HttpServerLimits limits) {
        server->stop();
        server.reset();
        startServer(limits);
    }
    // A cloud of 20000 plain samples is about 120 KB; its reservation
    // adds 64 KiB for the header.
    static constexpr uint64_t kAllowance = 64u << 10;
};

TEST_F(CacheBudgetTest, TheLeastRecentlyUsedCloudIsEvictedToMakeRoom) {
    startServer();
    const std::string a = build(1), b = build(2);
    const uint64_t size = fs::file_size(cloudFile(a));
    ASSERT_EQ(fs::file_size(cloudFile(b)), size);
    // Room for two clouds and a half: a third build must evict one.
    server::HttpServerLimits limits = testLimits();
    limits.cacheMaxBytes = size * 5 / 2 + kAllowance;
    restart(limits);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    EXPECT_EQ(download(a).status, 200);  // a is now the most recently used
    const std::string c = build(3);
    EXPECT_TRUE(fs::exists(cloudFile(a)));
    EXPECT_FALSE(fs::exists(cloudFile(b)));
    EXPECT_TRUE(fs::exists(cloudFile(c)));
    EXPECT_EQ(metric("mcvr_cloud_evictions_total"), 1);
    EXPECT_EQ(metric("mcvr_cloud_cache_bytes"), double(2 * size));
    EXPECT_EQ(metric("mcvr_cloud_cache_budget_bytes"), double(limits.cacheMaxBytes));
    EXPECT_TRUE(logHas("\"cloud_evicted\""));
    // An evicted cloud is gone, and built again on request.
    expectError(download(b), 404, "not_found");
    EXPECT_EQ(build(2), b);
}

TEST_F(CacheBudgetTest, ACloudThatCannotFitIsRefusedWithTheOption) {
    server::HttpServerLimits limits = testLimits();
    limits.cacheMaxBytes = 100u << 10;  // less than one cloud
    startServer(limits);
    const HttpReply r = get(cloudQuery(1));
    expectError(r, 507, "cache_full");
    EXPECT_NE(r.body.find("--cache-max-gb"), std::string::npos) << r.body;
    EXPECT_EQ(metric("mcvr_cloud_builds_refused_total{limit=\"budget\"}"), 1);
    EXPECT_TRUE(fs::is_empty(cacheDir / "clouds"));
}

TEST_F(CacheBudgetTest, ACloudInUseIsNotEvicted) {
    startServer();
    const std::string a = build(1);
    const uint64_t size = fs::file_size(cloudFile(a));
    server::HttpServerLimits limits = testLimits();
    limits.cacheMaxBytes = size * 3 / 2 + kAllowance;  // one cloud and a half
    restart(limits);
    {
        // A reader of a, as another replica on the folder holds it.
        auto reader = server::FileLock::tryShare(cacheDir / "locks" / (a + ".lock"));
        ASSERT_TRUE(reader);
        expectError(get(cloudQuery(2)), 507, "cache_full");
        EXPECT_TRUE(fs::exists(cloudFile(a)));
    }
    build(2);
    EXPECT_FALSE(fs::exists(cloudFile(a)));
    EXPECT_EQ(metric("mcvr_cloud_evictions_total"), 1);
}

// The download has its file open when the eviction removes the name: it
// reads on from the inode and gets every byte.
TEST_F(CacheBudgetTest, ADownloadUnderWayOutlivesTheEvictionOfItsCloud) {
    startServer();
    const uint64_t samples = uint64_t(4) << 20;  // 24 MiB plain: more than the socket buffers
    const std::string a = build(1, samples);
    const std::string whole = fileContents(cloudFile(a));
    server::HttpServerLimits limits = testLimits();
    limits.cacheMaxBytes = whole.size() * 3 / 2;
    restart(limits);
    const HeaderList revalidate = {{"If-None-Match", "\"" + a + "\""}};
    for (int i = 0; i < 500 && get("/api/v1/clouds/" + a, revalidate).status != 304; ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(20));  // checked after the restart
    RawConnection download(port, 64 << 10);
    download.send("GET /api/v1/clouds/" + a +
                  " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n");
    // The response has begun (the file is open) and its lease is released.
    std::string got = download.readUntilClosed(std::chrono::milliseconds(300));
    ASSERT_FALSE(got.empty());
    build(2, samples);
    EXPECT_FALSE(fs::exists(cloudFile(a)));
    bool closed = false;
    got += download.readUntilClosed(std::chrono::seconds(30), &closed);
    EXPECT_TRUE(closed);
    const size_t body = got.find("\r\n\r\n");
    ASSERT_NE(body, std::string::npos);
    EXPECT_EQ(got.size() - body - 4, whole.size());
    EXPECT_TRUE(got.substr(body + 4) == whole);
}

TEST_F(CacheBudgetTest, AClientMayHaveOnlySoManyParameterSetsOfAVolumeBuilt) {
    server::HttpServerLimits limits = testLimits();
    limits.maxCloudsPerVolume = 2;
    startServer(limits);
    build(1);
    build(2);
    const HttpReply r = get(cloudQuery(3));
    expectError(r, 403, "too_many_clouds");
    EXPECT_NE(r.body.find("--max-clouds-per-volume"), std::string::npos) << r.body;
    EXPECT_EQ(metric("mcvr_cloud_builds_refused_total{limit=\"clouds_per_volume\"}"), 1);
    // Built clouds are still served, the default cloud and other volumes built.
    EXPECT_EQ(get(cloudQuery(1)).status, 200);
    EXPECT_EQ(get("/api/v1/volumes/blob/cloud").status, 202);  // its job has started
    EXPECT_EQ(waitForCloud("/api/v1/volumes/cube/cloud?samples=20000&seed=3").value("state", ""),
              "ready");
    // The count is of the clouds in the folder: it holds across a restart.
    restart(limits);
    expectError(get(cloudQuery(3)), 403, "too_many_clouds");
}

TEST_F(CacheBudgetTest, TheStreamSaysWhichLimitRefusedItsCloud) {
    server::HttpServerLimits limits = testLimits();
    limits.maxCloudsPerVolume = 1;
    startServer(limits);
    build(1);
    RawStream s(port, "blob");
    s.greet();
    protocol::Stream st;
    st.cloud.params = protocol::CloudParams{"blob", 20000};
    st.cloud.params->seed = 2;
    s.sendText(protocol::serialize(protocol::ClientMessage{st}));
    protocol::ServerMessage m = s.readMessage();
    while (std::holds_alternative<protocol::Progress>(m)) m = s.readMessage();
    ASSERT_TRUE(std::holds_alternative<protocol::ErrorMessage>(m)) << protocol::messageType(m);
    const auto& error = std::get<protocol::ErrorMessage>(m);
    EXPECT_EQ(error.code, protocol::ErrorCode::LimitExceeded);
    EXPECT_NE(error.message.find("--max-clouds-per-volume"), std::string::npos) << error.message;
}

TEST_F(CacheBudgetTest, TokenHoldersOfAGuardedVolumeAreNotCounted) {
    useTokens(R"({"volumes": {"blob": ["s3cret"]}})");
    server::HttpServerLimits limits = testLimits();
    limits.maxCloudsPerVolume = 1;
    startServer(limits);
    const HeaderList auth = {{"Authorization", "Bearer s3cret"}};
    for (int seed : {1, 2}) {
        HttpReply r = get(cloudQuery(seed), auth);
        for (int i = 0; i < 3000 && r.status == 202; ++i) {
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
            r = get(cloudQuery(seed), auth);
        }
        EXPECT_EQ(r.status, 200) << r.body;
    }
}

}  // namespace
}  // namespace mcvr::test
