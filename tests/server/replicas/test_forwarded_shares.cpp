// Per-client shares behind a proxy (serve --trust-proxy): the client
// address a proxy reports (Forwarded for=, X-Forwarded-For) and parsed
// strictly; the shares of two clients behind one proxy kept apart, also
// behind docker/nginx.conf, which overwrites what a client says; and a
// forged header that changes nothing when the server trusts no proxy.

#include "server/net/policy/client_shares.h"
#include "server/net/policy/forwarded.h"

#include "tests/server/nginx_fixture.h"
#include "tests/server/server_fixture.h"

namespace mcvr::test {
namespace {

using namespace std::chrono_literals;
using server::ClientShares;
namespace ip = boost::asio::ip;

std::optional<std::string> forwardedFor(const HeaderList& headers) {
    server::Request r;
    for (const auto& [name, value] : headers) r.insert(name, value);
    const auto address = server::forwardedFor(r);
    if (!address) return std::nullopt;
    return address->to_string();
}

TEST(ForwardedFor, TheLastProxysWordForwardedFirst) {
    using H = HeaderList;
    EXPECT_EQ(forwardedFor(H{{"X-Forwarded-For", "10.0.0.1"}}), "10.0.0.1");
    EXPECT_EQ(forwardedFor(H{{"X-Forwarded-For", "6.6.6.6, 10.0.0.2"}}), "10.0.0.2");
    EXPECT_EQ(forwardedFor(H{{"X-Forwarded-For", "6.6.6.6"}, {"X-Forwarded-For", "10.0.0.3"}}),
              "10.0.0.3");
    EXPECT_EQ(forwardedFor(H{{"Forwarded", "for=10.0.0.4;proto=https"}}), "10.0.0.4");
    EXPECT_EQ(forwardedFor(H{{"Forwarded", "for=6.6.6.6, for=\"10.0.0.5:4711\""}}), "10.0.0.5");
    EXPECT_EQ(forwardedFor(H{{"Forwarded", "For=\"[2001:db8::17]:4711\""}}), "2001:db8::17");
    EXPECT_EQ(forwardedFor(H{{"X-Forwarded-For", "2001:db8::18"}}), "2001:db8::18");
    EXPECT_EQ(forwardedFor(H{{"Forwarded", "for=10.0.0.6"}, {"X-Forwarded-For", "10.0.0.7"}}),
              "10.0.0.6");
    // A Forwarded element without for= leaves X-Forwarded-For its say.
    EXPECT_EQ(forwardedFor(H{{"Forwarded", "proto=https"}, {"X-Forwarded-For", "10.0.0.8"}}),
              "10.0.0.8");
}

TEST(ForwardedFor, NoAddressWhereTheHeadersNameNone) {
    using H = HeaderList;
    for (const H& h : {H{}, H{{"X-Forwarded-For", ""}}, H{{"X-Forwarded-For", "unknown"}},
                       H{{"X-Forwarded-For", "10.0.0.1, "}}, H{{"X-Forwarded-For", "10.0.0.256"}},
                       H{{"X-Forwarded-For", "client.example"}}, H{{"Forwarded", "for=_hidden"}},
                       H{{"Forwarded", "for=\"[2001:db8::1\""}},
                       H{{"Forwarded", "for=\"[10.0.0.1]\""}}, H{{"Forwarded", "for=\"[::1]x\""}},
                       H{{"Forwarded", "for=10.0.0.1:80:90"}}, H{{"Forwarded", "for="}},
                       H{{"Forwarded", "for=unknown"}, {"X-Forwarded-For", "1.2.3.4"}}})
        EXPECT_EQ(forwardedFor(h), std::nullopt) << (h.empty() ? "" : h[0].second);
}

struct Shares {
    server::HttpLimits limits;
    server::HttpMetrics metrics;
    ClientShares shares;
    explicit Shares(bool trustProxy) : shares(limits, metrics, trustProxy) {
        limits.clientConnections = 2;
    }
    ClientShares::Lease fromProxy() {
        return std::move(*shares.admit(ip::make_address("127.0.0.1"), ClientShares::Clock::now()));
    }
};

TEST(ForwardedShares, EachReportedClientHasItsConnectionShare) {
    Shares s(true);
    ClientShares::Lease a1 = s.fromProxy(), a2 = s.fromProxy(), a3 = s.fromProxy(),
                        b = s.fromProxy();  // past the proxy's own share of 2
    EXPECT_TRUE(a1.follow(ip::make_address("10.0.0.1")));
    EXPECT_TRUE(a2.follow(ip::make_address("10.0.0.1")));
    EXPECT_EQ(a1.client(), "10.0.0.1");
    EXPECT_FALSE(a3.follow(ip::make_address("10.0.0.1"))) << "10.0.0.1 holds its two";
    EXPECT_EQ(a3.client(), "127.0.0.1");
    EXPECT_TRUE(b.follow(ip::make_address("10.0.0.2")));
    EXPECT_TRUE(a2.follow(std::nullopt)) << "no header: the peer's share again";
    EXPECT_EQ(a2.client(), "127.0.0.1");
    EXPECT_TRUE(a3.follow(ip::make_address("10.0.0.1"))) << "a2 gave its place back";
}

TEST(ForwardedShares, WithoutTrustTheLeaseStaysWithItsPeer) {
    Shares s(false);
    ClientShares::Lease a = s.fromProxy();
    EXPECT_TRUE(a.follow(ip::make_address("10.0.0.1")));
    EXPECT_EQ(a.client(), "127.0.0.1");
}

class ForwardedSharesOnLoopback : public ServerFixture {
  protected:
    void startWithRate() {
        server::HttpServerLimits l = testLimits();
        l.clientRequestRate = 0.1;  // no token comes back while the test runs
        l.clientRequestBurst = 3;
        startServer(l);
    }
    int statusFor(const std::string& forwardedFor) {
        return get("/api/v1/volumes", {{"X-Forwarded-For", forwardedFor}}).status;
    }
};

TEST_F(ForwardedSharesOnLoopback, TwoClientsBehindTheProxyGetAShareEach) {
    trustProxy = true;
    startWithRate();
    for (int i = 0; i < 3; ++i) EXPECT_EQ(statusFor("10.0.0.1"), 200) << i;
    EXPECT_EQ(statusFor("10.0.0.1"), 429);
    for (int i = 0; i < 3; ++i) EXPECT_EQ(statusFor("10.0.0.2"), 200) << i;
    EXPECT_EQ(statusFor("10.0.0.2"), 429);
    // A malformed header is the proxy's own request: the peer's share.
    for (int i = 0; i < 3; ++i) EXPECT_EQ(statusFor("garbage"), 200) << i;
    EXPECT_EQ(get("/api/v1/volumes").status, 429);
}

TEST_F(ForwardedSharesOnLoopback, AForgedHeaderChangesNothingWithoutTrustProxy) {
    startWithRate();
    for (int i = 0; i < 3; ++i) EXPECT_EQ(statusFor("10.0.0." + std::to_string(i)), 200) << i;
    EXPECT_EQ(statusFor("10.0.0.9"), 429) << "one peer, one share, whatever it claims";
}

// docker/nginx.conf in front of a server that trusts it and keeps shares
// smaller than nginx's own, so that the server's refusals (JSON) come first.
class SharesBehindNginx : public ForwardedSharesOnLoopback {
  protected:
    void SetUp() override {
        if (const std::string why = nginxMissing(); !why.empty()) GTEST_SKIP() << why;
        ForwardedSharesOnLoopback::SetUp();
        allowHosts = {"mcvr"};
        trustProxy = true;
        startWithRate();
        nginx.start(proxyDir.path(), {port});
    }
    void TearDown() override {
        EXPECT_EQ(nginx.stop(), 0) << nginx.errorLog();
        ForwardedSharesOnLoopback::TearDown();
    }
    HttpReply from(const std::string& source, const HeaderList& headers = {}) {
        return httpRequest(nginx.port(), "/api/v1/volumes", headers, bhttp::verb::get, source);
    }

    TempDir proxyDir;
    NginxProxy nginx;
};

TEST_F(SharesBehindNginx, EachClientAddressHasItsShareAtTheServer) {
    // nginx's /healthz check at start spent none: it is exempt.
    for (int i = 0; i < 3; ++i) EXPECT_EQ(from("127.0.0.2").status, 200) << i;
    const HttpReply refused = from("127.0.0.2", {{"X-Forwarded-For", "10.9.9.9"}});
    EXPECT_EQ(refused.status, 429) << "nginx overwrites the client's own X-Forwarded-For";
    EXPECT_NE(refused.body.find("too_many_requests"), std::string::npos) << refused.body;
    for (int i = 0; i < 3; ++i) EXPECT_EQ(from("127.0.0.3").status, 200) << i;
    EXPECT_EQ(from("127.0.0.3").status, 429);
}

}  // namespace
}  // namespace mcvr::test
