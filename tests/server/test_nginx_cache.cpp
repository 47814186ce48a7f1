// nginx, the stock caching reverse proxy, in front of a real mcvr server on
// loopback: cloud bytes are immutable and content-addressed, so a second
// client is served from nginx's cache without reaching the server, and any
// byte range through the cache is the same bytes as from the server.

#include <netinet/in.h>
#include <sys/socket.h>

#include <filesystem>
#include <fstream>

#include "tests/server/error_reply.h"
#include "tests/server/server_fixture.h"
#include "tests/support/child_process.h"

namespace mcvr::test {
namespace {

using namespace std::chrono_literals;
using json = nlohmann::json;

const char* const kNginx = "/usr/sbin/nginx";

/// A free loopback port: bound to port 0, read, released. nginx needs a port
/// number in its configuration, so the test cannot let it choose.
uint16_t freePort() {
    const int fd = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t length = sizeof a;
    if (fd < 0 || bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
        getsockname(fd, reinterpret_cast<sockaddr*>(&a), &length) != 0)
        throw std::runtime_error("no free loopback port");
    close(fd);
    return ntohs(a.sin_port);
}

/// The configuration docker/nginx.conf holds, pointed at `upstream` and with
/// every path inside `dir`. master_process off keeps one process under the
/// test's user, so the cache folder needs no other owner.
std::string nginxConfig(const std::filesystem::path& dir, uint16_t listen, uint16_t upstream) {
    const std::string d = dir.string();
    return "daemon off;\nmaster_process off;\npid " + d + "/nginx.pid;\nerror_log " + d +
           "/error.log info;\nevents { worker_connections 64; }\nhttp {\n"
           "  access_log " +
           d +
           "/access.log;\n"
           "  client_body_temp_path " +
           d + "/body;\n  proxy_temp_path " + d +
           "/proxy;\n"
           "  fastcgi_temp_path " +
           d + "/fastcgi;\n  uwsgi_temp_path " + d +
           "/uwsgi;\n"
           "  scgi_temp_path " +
           d +
           "/scgi;\n"
           "  proxy_cache_path " +
           d +
           "/cache levels=1:2 keys_zone=clouds:1m max_size=256m "
           "inactive=7d use_temp_path=off;\n"
           "  server {\n    listen 127.0.0.1:" +
           std::to_string(listen) +
           ";\n"
           "    location /api/v1/clouds/ {\n"
           "      proxy_pass http://127.0.0.1:" +
           std::to_string(upstream) +
           ";\n"
           "      proxy_http_version 1.1;\n"
           "      proxy_cache clouds;\n      proxy_cache_valid 200 7d;\n"
           "      proxy_cache_lock on;\n"
           "      add_header X-Cache-Status $upstream_cache_status always;\n    }\n"
           "    location / {\n      proxy_pass http://127.0.0.1:" +
           std::to_string(upstream) + ";\n      proxy_http_version 1.1;\n    }\n  }\n}\n";
}

class NginxCache : public ServerFixture {
  protected:
    void SetUp() override {
        if (!std::filesystem::exists(kNginx))
            GTEST_SKIP() << kNginx << " is not installed (scripts/install-deps.sh installs nginx)";
        ServerFixture::SetUp();
        startServer();
        proxyPort = freePort();
        const auto conf = proxyDir.path() / "nginx.conf";
        std::ofstream(conf) << nginxConfig(proxyDir.path(), proxyPort, port);
        nginx = startChild(kNginx, {"-p", proxyDir.path().string(), "-e",
                                    (proxyDir.path() / "error.log").string(), "-c", conf.string()});
        waitUntilListening();
    }
    void TearDown() override {
        if (nginx.pid > 0) {
            kill(nginx.pid, SIGQUIT);  // graceful: finish requests, then exit
            EXPECT_EQ(waitExit(nginx.pid, 10s), 0) << errorLog();
            std::fclose(nginx.err);
        }
        ServerFixture::TearDown();
    }

    void waitUntilListening() {
        const auto deadline = std::chrono::steady_clock::now() + 10s;
        while (std::chrono::steady_clock::now() < deadline) {
            try {
                if (httpGet(proxyPort, "/healthz").status == 200) return;
            } catch (const std::exception&) {
            }
            std::this_thread::sleep_for(20ms);
        }
        FAIL() << "nginx did not answer on port " << proxyPort << ": " << errorLog();
    }

    std::string errorLog() const {
        std::ifstream in(proxyDir.path() / "error.log");
        return std::string(std::istreambuf_iterator<char>(in), {});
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
    uint16_t proxyPort = 0;
    Child nginx;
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

}  // namespace
}  // namespace mcvr::test
