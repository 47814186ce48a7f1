// Which names a request may call the server by and which pages may open its
// WebSockets: HostPolicy on its own, then a real server on loopback, where a
// rebound name gets 421, a page of another site cannot open a stream or a
// render WebSocket, and IIIF's ids and Location never carry an unchecked
// Host.

#include "server/net/policy/host_policy.h"

#include <boost/beast/websocket.hpp>

#include "core/util/error.h"
#include "server/net/json_error.h"
#include "tests/server/server_fixture.h"

namespace mcvr::test {
namespace {

using server::HostPolicy;

int hostStatus(const HostPolicy& p, const std::string& host) {
    try {
        p.checkHost(host);
        return 200;
    } catch (const server::HttpError& e) {
        return int(e.status());
    }
}

int originStatus(const HostPolicy& p, const std::string& origin, const std::string& host) {
    try {
        p.checkOrigin(origin, host);
        return 200;
    } catch (const server::HttpError& e) {
        return int(e.status());
    }
}

server::Request hostRequest(const std::string& host) {
    server::Request r{server::beast_http::verb::get, "/", 11};
    if (!host.empty()) r.set(server::beast_http::field::host, host);
    return r;
}

TEST(HostPolicy, ALoopbackServerTakesAddressesAndLocalhostAndNoOtherName) {
    const HostPolicy p;
    for (const char* host : {"127.0.0.1", "127.0.0.1:8080", "localhost", "LocalHost:80",
                             "[::1]:8080", "[::1]", "10.1.2.3", ""})
        EXPECT_EQ(hostStatus(p, host), 200) << host;
    for (const char* host :
         {"evil.example", "evil.example:8080", "localhost.evil.example", "127.0.0.1.evil.example"})
        EXPECT_EQ(hostStatus(p, host), 421) << host;
    for (const char* host :
         {"a b", "x:", "x:123456", "x:8o", "[::1", "[zz]:1", "<script>", "a\"b", "host:1:2"})
        EXPECT_EQ(hostStatus(p, host), 400) << host;
}

TEST(HostPolicy, NamesComeFromAllowHostAndThePublicUrl) {
    HostPolicy::Options o;
    o.bind = "10.0.0.5";
    o.allowHosts = {"Mcvr"};
    o.publicUrl = "https://images.example/mcvr/";
    const HostPolicy p(o);
    EXPECT_EQ(hostStatus(p, "mcvr:8080"), 200);
    EXPECT_EQ(hostStatus(p, "images.example"), 200);
    EXPECT_EQ(hostStatus(p, "localhost"), 421) << "not a loopback or wildcard bind";
    EXPECT_EQ(hostStatus(p, "10.0.0.5:8080"), 200);
    EXPECT_EQ(p.baseUrl(hostRequest("mcvr:8080"), false), "https://images.example/mcvr");
    EXPECT_EQ(HostPolicy().baseUrl(hostRequest("127.0.0.1:9"), false), "http://127.0.0.1:9");
    EXPECT_EQ(HostPolicy().baseUrl(hostRequest(""), false), "http://localhost");
}

TEST(HostPolicy, BadOptionsAreRefusedWithTheOptionsName) {
    auto message = [](HostPolicy::Options o) {
        try {
            HostPolicy p(o);
        } catch (const ArgumentError& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    HostPolicy::Options o;
    o.publicUrl = "ftp://x";
    EXPECT_NE(message(o).find("--public-url ftp://x"), std::string::npos);
    o = {};
    o.allowOrigins = {"https://a.example/page"};
    EXPECT_NE(message(o).find("--allow-origin"), std::string::npos);
    o = {};
    o.allowHosts = {"a.example:80"};
    EXPECT_NE(message(o).find("--allow-host"), std::string::npos);
}

TEST(HostPolicy, OriginsAreTheServersOwnOrAllowed) {
    HostPolicy::Options o;
    o.allowOrigins = {"https://viewer.example"};
    o.publicUrl = "https://images.example";
    const HostPolicy p(o);
    EXPECT_EQ(originStatus(p, "", "127.0.0.1:8080"), 200) << "no Origin: not a browser";
    EXPECT_EQ(originStatus(p, "http://127.0.0.1:8080", "127.0.0.1:8080"), 200);
    EXPECT_EQ(originStatus(p, "https://viewer.example", "127.0.0.1:8080"), 200);
    EXPECT_EQ(originStatus(p, "https://images.example", "mcvr"), 200);
    for (const char* origin :
         {"http://evil.example", "http://127.0.0.1:8081", "null",
          "https://viewer.example.evil.example", "https://images.ex", "http://127.0.0.1:8080/x"})
        EXPECT_EQ(originStatus(p, origin, "127.0.0.1:8080"), 403) << origin;
}

// ---- on loopback ----------------------------------------------------------------

using HostChecks = ServerFixture;

TEST_F(HostChecks, ARequestByAnotherNameGets421) {
    startServer();
    const HttpReply r = get("/api/v1/volumes", {{"Host", "rebound.example:8080"}});
    EXPECT_EQ(r.status, 421) << r.body;
    EXPECT_NE(r.body.find("misdirected_request"), std::string::npos);
    EXPECT_NE(r.body.find("--allow-host"), std::string::npos);
    EXPECT_EQ(get("/api/v1/volumes", {{"Host", "localhost:8080"}}).status, 200);
}

/// The status of a WebSocket upgrade of `target` with `origin`.
int upgradeStatus(uint16_t port, const std::string& target, const std::string& origin) {
    net::io_context io;
    boost::beast::websocket::stream<net::ip::tcp::socket> ws(io);
    ws.next_layer().connect({net::ip::make_address("127.0.0.1"), port});
    ws.set_option(boost::beast::websocket::stream_base::decorator(
        [&](boost::beast::websocket::request_type& req) {
            if (!origin.empty()) req.set(bhttp::field::origin, origin);
        }));
    boost::beast::websocket::response_type res;
    boost::system::error_code ec;
    ws.handshake(res, "127.0.0.1:" + std::to_string(port), target, ec);
    return int(res.result_int());
}

TEST_F(HostChecks, AWebSocketFromAnotherSitesPageGets403) {
    startServer();
    const std::string own = "http://127.0.0.1:" + std::to_string(port);
    for (const char* target : {"/api/v1/volumes/blob/stream", "/api/v1/volumes/blob/render/ws"}) {
        EXPECT_EQ(upgradeStatus(port, target, "http://evil.example"), 403) << target;
        EXPECT_EQ(upgradeStatus(port, target, own), 101) << target;
        EXPECT_EQ(upgradeStatus(port, target, ""), 101) << target;
    }
}

TEST_F(HostChecks, IiifIdsAndLocationsUseTheCheckedHostOrThePublicUrl) {
    startServer();
    // A Host that would break out of the JSON or the header never gets in.
    const HttpReply bad = get("/iiif/3/blob,30,10", {{"Host", "x\"><script>"}});
    EXPECT_EQ(bad.status, 400);
    EXPECT_EQ(bad.header("location"), "");
    EXPECT_EQ(get("/iiif/3/blob,30,10", {{"Host", "evil.example"}}).status, 421);
    const HttpReply local = get("/iiif/3/blob,30,10", {{"Host", "localhost:8080"}});
    EXPECT_EQ(local.status, 303);
    EXPECT_EQ(local.header("location"), "http://localhost:8080/iiif/3/blob,30,10/info.json");
}

TEST_F(HostChecks, ThePublicUrlNamesIiifIds) {
    publicUrl = "https://images.example/mcvr";
    startServer();
    const HttpReply r = get("/iiif/3/blob,30,10/info.json", {{"Host", "images.example"}});
    ASSERT_EQ(r.status, 200) << r.body;
    EXPECT_EQ(nlohmann::json::parse(r.body)["id"], "https://images.example/mcvr/iiif/3/blob,30,10");
    EXPECT_EQ(get("/iiif/3/blob,30,10").header("location"),
              "https://images.example/mcvr/iiif/3/blob,30,10/info.json");
}

}  // namespace
}  // namespace mcvr::test
