// nginx, the stock caching reverse proxy, in front of a real mcvr server on
// loopback: cloud bytes are immutable and content-addressed, so a second
// client is served from nginx's cache without reaching the server, and any
// byte range through the cache is the same bytes as from the server.

#include "tests/server/error_reply.h"
#include "tests/server/nginx_fixture.h"
#include "tests/server/server_fixture.h"

namespace mcvr::test {
namespace {

using namespace std::chrono_literals;
using json = nlohmann::json;

class NginxCache : public ServerFixture {
  protected:
    void SetUp() override {
        if (const std::string why = nginxMissing(); !why.empty()) GTEST_SKIP() << why;
        ServerFixture::SetUp();
        allowHosts = {"mcvr"};  // nginx asks its upstream by that name, as compose.yaml has it
        server::HttpServerLimits limits = testLimits();
        limits.clientConnections = 0;  // the shares are nginx's (compose.yaml)
        startServer(limits);
        nginx.start(proxyDir.path(), {port});
        proxyPort = nginx.port();
    }
    void TearDown() override {
        EXPECT_EQ(nginx.stop(), 0) << nginx.errorLog();
        ServerFixture::TearDown();
    }

    /// A built cloud's download path, through the server directly.
    std::string cloudPath() {
        const json ready = waitForCloud(
            "/api/v1/volumes/blob/cloud?samples=200000&seed=5&coding=plain&chunks=64K");
        EXPECT_EQ(ready["state"], "ready");
        return ready["url"];
    }

    /// Requests for the cloud's bytes that reached the server.
    double cloudRequestsAtServer(int status) {
        return metric("mcvr_http_requests_total{route=\"/api/v1/clouds/{hash}\",status=\"" +
                      std::to_string(status) + "\"}");
    }

    TempDir proxyDir;
    NginxProxy nginx;
    uint16_t proxyPort = 0;
};

TEST_F(NginxCache, SecondClientIsServedFromTheCache) {
    const std::string path = cloudPath();
    const HttpReply direct = get(path);
    ASSERT_EQ(direct.status, 200);
    ASSERT_GT(direct.body.size(), 100000u);  // 200K samples: big enough to matter
    const double before = std::max(0.0, cloudRequestsAtServer(200));

    const HttpReply first = httpGet(proxyPort, path);
    EXPECT_EQ(first.status, 200);
    EXPECT_EQ(first.header("x-cache-status"), "MISS");
    EXPECT_EQ(first.body, direct.body);
    EXPECT_EQ(first.header("etag"), direct.header("etag"));
    EXPECT_EQ(cloudRequestsAtServer(200), before + 1);

    const HttpReply second = httpGet(proxyPort, path);
    EXPECT_EQ(second.status, 200);
    EXPECT_EQ(second.header("x-cache-status"), "HIT");
    EXPECT_EQ(second.body, direct.body);
    EXPECT_EQ(second.header("etag"), direct.header("etag"));
    EXPECT_NE(second.header("cache-control").find("immutable"), std::string::npos);
    EXPECT_EQ(cloudRequestsAtServer(200), before + 1) << "the second client reached the server";
}

TEST_F(NginxCache, RangesThroughTheCacheAreTheServersBytes) {
    const std::string path = cloudPath();
    const std::string whole = get(path).body;
    ASSERT_EQ(httpGet(proxyPort, path).status, 200);  // fills the cache
    struct Case {
        std::string range;
        size_t first, length;
    };
    const size_t n = whole.size();
    for (const Case& c : {Case{"bytes=0-99", 0, 100}, Case{"bytes=1000-65535", 1000, 64536},
                          Case{"bytes=" + std::to_string(n - 10) + "-", n - 10, 10},
                          Case{"bytes=-4096", n - 4096, 4096}}) {
        const HttpReply viaProxy = httpGet(proxyPort, path, {{"Range", c.range}});
        const HttpReply viaServer = get(path, {{"Range", c.range}});
        EXPECT_EQ(viaProxy.status, 206) << c.range;
        EXPECT_EQ(viaServer.status, 206) << c.range;
        EXPECT_EQ(viaProxy.header("x-cache-status"), "HIT") << c.range;
        EXPECT_EQ(viaProxy.body, whole.substr(c.first, c.length)) << c.range;
        EXPECT_EQ(viaProxy.body, viaServer.body) << c.range;
        EXPECT_EQ(viaProxy.header("content-range"), viaServer.header("content-range")) << c.range;
    }
}

TEST_F(NginxCache, TheApiPassesThroughUncached) {
    const HttpReply list = httpGet(proxyPort, "/api/v1/volumes");
    EXPECT_EQ(list.status, 200);
    EXPECT_EQ(json::parse(list.body), json::parse(get("/api/v1/volumes").body));
    EXPECT_EQ(list.header("x-cache-status"), "");
    const HttpReply missing = httpGet(proxyPort, "/api/v1/clouds/" + std::string(32, '0'));
    expectError(missing, 404, "not_found");
}

// Each client address has its own share at nginx: one past its burst gets
// 429 while another address, and /healthz from the first, still get through.
TEST_F(NginxCache, EachClientHasItsShareOfRequestsAndHealthChecksAreExempt) {
    int refused = 0;
    // 50 a second with a burst of 100: a client that asks as fast as it can
    // runs past it within a few seconds on any machine.
    for (int i = 0; i < 2000 && refused == 0; ++i)
        refused +=
            httpRequest(proxyPort, "/api/v1/volumes", {}, bhttp::verb::get, "127.0.0.2").status ==
            429;
    EXPECT_EQ(refused, 1) << "2000 requests never ran past the share";
    EXPECT_EQ(httpRequest(proxyPort, "/healthz", {}, bhttp::verb::get, "127.0.0.2").status, 200);
    EXPECT_EQ(httpRequest(proxyPort, "/api/v1/volumes", {}, bhttp::verb::get, "127.0.0.3").status,
              200);
}

}  // namespace
}  // namespace mcvr::test
