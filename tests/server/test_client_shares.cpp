// Each client's share of the transport: ClientShares on its own with a clock
// the tests move, then a real server on loopback with clients on addresses
// of their own (127.0.0.2, 127.0.0.3, ...): a client over its connection
// share or its request rate is refused while another is served, and
// /healthz and /metrics are still answered to it, and once the server's
// connection limit is reached, through the reserve.

#include "server/net/policy/client_shares.h"

#include "tests/server/server_fixture.h"

namespace mcvr::test {
namespace {

using namespace std::chrono_literals;
using server::ClientShares;
using Kind = ClientShares::Kind;
namespace ip = boost::asio::ip;

int statusLineCode(const std::string& reply) {
    if (reply.rfind("HTTP/1.1 ", 0) != 0) return 0;
    return std::atoi(reply.c_str() + 9);
}

server::HttpLimits shareLimits() {
    server::HttpLimits l;
    l.maxConnections = 6;
    l.clientConnections = 2;
    l.clientRequestRate = 10;
    l.clientRequestBurst = 3;
    l.reserveConnections = 3;
    l.reservePerClient = 1;
    return l;
}

struct Shares {
    server::HttpLimits limits = shareLimits();
    server::HttpMetrics metrics;
    ClientShares shares{limits, metrics};
    ClientShares::Clock::time_point t0 = ClientShares::Clock::now();

    std::optional<ClientShares::Lease> admit(const std::string& address) {
        return shares.admit(ip::make_address(address), t0);
    }
};

TEST(ClientShares, AClientPastItsShareGetsOneReserveConnectionThenNone) {
    Shares s;
    auto a1 = s.admit("10.0.0.1"), a2 = s.admit("10.0.0.1"), a3 = s.admit("10.0.0.1");
    ASSERT_TRUE(a1 && a2 && a3);
    EXPECT_EQ(a1->kind(), Kind::Full);
    EXPECT_EQ(a2->kind(), Kind::Full);
    EXPECT_EQ(a3->kind(), Kind::ExemptOnly);
    EXPECT_FALSE(s.admit("10.0.0.1"));
    auto b = s.admit("10.0.0.2");  // another client is not held back
    ASSERT_TRUE(b);
    EXPECT_EQ(b->kind(), Kind::Full);
    EXPECT_EQ(s.metrics.overClientConnections.load(), 2u);
    EXPECT_EQ(s.metrics.reserveOpen.load(), 1);
    a1.reset();  // a closed connection gives its place back
    auto again = s.admit("10.0.0.1");
    ASSERT_TRUE(again);
    EXPECT_EQ(again->kind(), Kind::Full);
}

TEST(ClientShares, TheServersLimitLeavesTheReserveAndThenRefuses) {
    Shares s;
    std::vector<ClientShares::Lease> held;
    for (int i = 0; i < 6; ++i) held.push_back(std::move(*s.admit("10.0.1." + std::to_string(i))));
    EXPECT_EQ(s.shares.fullOpen(), 6);
    for (int i = 0; i < 3; ++i) {
        auto r = s.admit("10.0.2." + std::to_string(i));
        ASSERT_TRUE(r);
        EXPECT_EQ(r->kind(), Kind::ExemptOnly);
        held.push_back(std::move(*r));
    }
    EXPECT_FALSE(s.admit("10.0.3.1")) << "the reserve is full";
    EXPECT_EQ(s.metrics.overServerConnections.load(), 4u);
    held.clear();
    EXPECT_EQ(s.shares.fullOpen(), 0);
    EXPECT_EQ(s.metrics.reserveOpen.load(), 0);
}

TEST(ClientShares, RequestsSpendTheBurstThenTheRate) {
    Shares s;
    auto lease = s.admit("10.0.0.1");
    ASSERT_TRUE(lease);
    double wait = 0;
    for (int i = 0; i < 3; ++i) EXPECT_TRUE(lease->takeRequest(s.t0, &wait)) << i;
    EXPECT_FALSE(lease->takeRequest(s.t0, &wait));
    EXPECT_NEAR(wait, 0.1, 1e-9) << "one token at 10 a second";
    EXPECT_FALSE(lease->takeRequest(s.t0 + 99ms, &wait));
    EXPECT_TRUE(lease->takeRequest(s.t0 + 101ms, &wait));
    EXPECT_EQ(s.metrics.overClientRequests.load(), 2u);
    // The bucket is the client's, not the connection's.
    auto other = s.admit("10.0.0.1");
    EXPECT_FALSE(other->takeRequest(s.t0 + 101ms, &wait));
    EXPECT_TRUE(other->takeRequest(s.t0 + 1s, &wait));
}

TEST(ClientShares, ZeroTurnsEachShareOff) {
    Shares s;
    s.limits.clientConnections = 0;
    s.limits.clientRequestRate = 0;
    std::vector<ClientShares::Lease> held;
    for (int i = 0; i < 6; ++i) {
        auto r = s.admit("10.0.0.1");
        ASSERT_TRUE(r);
        EXPECT_EQ(r->kind(), Kind::Full);
        for (int k = 0; k < 100; ++k) EXPECT_TRUE(r->takeRequest(s.t0, nullptr));
        held.push_back(std::move(*r));
    }
}

TEST(ClientShares, AClientIsItsAddressOrItsIpv6Slash64) {
    EXPECT_EQ(ClientShares::clientOf(ip::make_address("127.0.0.2")), "127.0.0.2");
    EXPECT_EQ(ClientShares::clientOf(ip::make_address("::ffff:10.1.2.3")), "10.1.2.3");
    EXPECT_EQ(ClientShares::clientOf(ip::make_address("2001:db8:1:2:aaaa::1")),
              ClientShares::clientOf(ip::make_address("2001:db8:1:2:bbbb::9")));
    EXPECT_NE(ClientShares::clientOf(ip::make_address("2001:db8:1:2::1")),
              ClientShares::clientOf(ip::make_address("2001:db8:1:3::1")));
}

TEST(ClientShares, ClientsWithNothingLeftToRememberAreForgotten) {
    Shares s;
    for (int i = 0; i < 5000; ++i) {
        auto lease = s.admit("10.1." + std::to_string(i / 256) + "." + std::to_string(i % 256));
        ASSERT_TRUE(lease);
    }
    EXPECT_EQ(s.shares.clients(), 0u) << "no connection open, every bucket full";
    auto spent = s.admit("10.9.9.9");
    spent->takeRequest(s.t0, nullptr);
    spent.reset();
    EXPECT_EQ(s.shares.clients(), 1u) << "its bucket is refilling: forgetting it would refill it";
}

// ---- on loopback ----------------------------------------------------------------

class SharesOnLoopback : public ServerFixture {
  protected:
    void startWithShares(server::HttpServerLimits l) {
        l.clientConnections = 2;
        l.reserveConnections = 4;
        l.reservePerClient = 2;
        l.reserveTimeout = 500ms;
        startServer(l);
    }
    HttpReply getFrom(const std::string& source, const std::string& target) {
        return httpRequest(port, target, {}, bhttp::verb::get, source);
    }
    /// `n` connections from `source`, each accepted by the server.
    std::vector<std::unique_ptr<RawConnection>> hold(const std::string& source, int n) {
        const auto& open = server->metrics().http.connectionsOpen;
        const int64_t before = open.load();
        std::vector<std::unique_ptr<RawConnection>> held;
        for (int i = 0; i < n; ++i) held.push_back(std::make_unique<RawConnection>(port, source));
        const auto deadline = std::chrono::steady_clock::now() + 10s;
        while (open.load() < before + n && std::chrono::steady_clock::now() < deadline)
            std::this_thread::sleep_for(5ms);
        EXPECT_GE(open.load(), before + n) << "the server did not accept them";
        return held;
    }
};

TEST_F(SharesOnLoopback, AClientOverItsConnectionShareGetsOnlyHealthAndMetrics) {
    startWithShares(testLimits());
    const auto held = hold("127.0.0.2", 2);
    const HttpReply refused = getFrom("127.0.0.2", "/api/v1/volumes");
    EXPECT_EQ(refused.status, 503);
    EXPECT_NE(refused.body.find("too_many_connections"), std::string::npos);
    EXPECT_NE(refused.body.find("answers only /healthz and /metrics"), std::string::npos)
        << refused.body;
    EXPECT_EQ(getFrom("127.0.0.2", "/healthz").status, 200);
    EXPECT_EQ(getFrom("127.0.0.2", "/metrics").status, 200);
    EXPECT_EQ(getFrom("127.0.0.3", "/api/v1/volumes").status, 200) << "another client is served";
    EXPECT_GE(metric("mcvr_http_share_exceeded_total{share=\"client_connections\"}"), 3);
}

TEST_F(SharesOnLoopback, AReserveConnectionAnswersOneRequestAndCloses) {
    startWithShares(testLimits());
    const auto held = hold("127.0.0.2", 2);
    RawConnection c(port, "127.0.0.2");
    c.send(
        "GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\nGET /healthz HTTP/1.1\r\n"
        "Host: 127.0.0.1\r\n\r\n");
    bool closed = false;
    const std::string reply = c.readUntilClosed(3s, &closed);
    EXPECT_TRUE(closed);
    EXPECT_EQ(statusLineCode(reply), 200) << reply;
    EXPECT_EQ(reply.find("HTTP/1.1", 1), std::string::npos) << "a second answer: " << reply;
}

TEST_F(SharesOnLoopback, AReserveConnectionThatSendsNothingIsClosedByTheReserveTimeout) {
    server::HttpServerLimits l = testLimits();
    l.idleTimeout = 5s;
    startWithShares(l);  // a reserve timeout of 0.5 s
    const auto held = hold("127.0.0.2", 2);
    RawConnection c(port, "127.0.0.2");
    const auto start = std::chrono::steady_clock::now();
    bool closed = false;
    c.readUntilClosed(5s, &closed);
    const auto took = std::chrono::steady_clock::now() - start;
    EXPECT_TRUE(closed);
    EXPECT_GE(took, 400ms);
    EXPECT_LT(took, 3s) << "closed by the idle timeout, not the reserve's";
}

TEST_F(SharesOnLoopback, HealthIsAnsweredWhenTheServersLimitIsReached) {
    server::HttpServerLimits l = testLimits();
    l.maxConnections = 4;
    startWithShares(l);
    std::vector<std::unique_ptr<RawConnection>> held;
    for (const char* source : {"127.0.0.2", "127.0.0.3"})
        for (auto& c : hold(source, 2)) held.push_back(std::move(c));
    EXPECT_EQ(getFrom("127.0.0.1", "/healthz").status, 200);
    EXPECT_EQ(getFrom("127.0.0.1", "/api/v1/volumes").status, 503);
    EXPECT_GE(metric("mcvr_http_share_exceeded_total{share=\"server_connections\"}"), 2);
}

TEST_F(SharesOnLoopback, AClientPastItsRequestRateGets429WithRetryAfter) {
    server::HttpServerLimits l = testLimits();
    l.clientRequestRate = 1;
    l.clientRequestBurst = 5;
    startWithShares(l);
    for (int i = 0; i < 5; ++i) EXPECT_EQ(getFrom("127.0.0.2", "/api/v1/volumes").status, 200);
    const HttpReply refused = getFrom("127.0.0.2", "/api/v1/volumes");
    EXPECT_EQ(refused.status, 429);
    EXPECT_NE(refused.body.find("too_many_requests"), std::string::npos);
    EXPECT_EQ(refused.header("retry-after"), "1");
    EXPECT_EQ(getFrom("127.0.0.2", "/healthz").status, 200) << "health checks are exempt";
    EXPECT_EQ(getFrom("127.0.0.3", "/api/v1/volumes").status, 200) << "another client is served";
    EXPECT_GE(metric("mcvr_http_share_exceeded_total{share=\"client_requests\"}"), 1);
    std::this_thread::sleep_for(1100ms);  // one token more at 1 a second
    EXPECT_EQ(getFrom("127.0.0.2", "/api/v1/volumes").status, 200);
}

}  // namespace
}  // namespace mcvr::test
