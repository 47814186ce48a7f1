// Requests shaped to slip past the parser: transfer codings whose body's end
// a proxy could read differently (request smuggling), and WebSocket upgrades
// without a proper Sec-WebSocket-Key. Each is refused, and the bytes behind
// a refused request are never answered as a request of their own.

#include <string>

#include "tests/server/server_fixture.h"

namespace mcvr::test {
namespace {

using namespace std::chrono_literals;

int statusLineCode(const std::string& reply) {
    if (reply.rfind("HTTP/1.1 ", 0) != 0) return 0;
    return std::atoi(reply.c_str() + 9);
}

size_t responses(const std::string& reply) {
    size_t n = 0;
    for (size_t at = reply.find("HTTP/1.1 "); at != std::string::npos;
         at = reply.find("HTTP/1.1 ", at + 1))
        ++n;
    return n;
}

// What the server sends for `request` until it closes the connection.
std::string exchange(uint16_t port, const std::string& request, bool* closed) {
    RawConnection c(port);
    c.send(request);
    return c.readUntilClosed(3s, closed);
}

const std::string kSmuggled = "GET /api/v1/volumes HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";

using HostileRequests = ServerFixture;

TEST_F(HostileRequests, AnUnknownTransferCodingIs501AndWhatFollowsIsNotARequest) {
    startServer();
    bool closed = false;
    const std::string reply = exchange(
        port, "GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\nTransfer-Encoding: gzip\r\n\r\n" + kSmuggled,
        &closed);
    EXPECT_TRUE(closed);
    EXPECT_EQ(statusLineCode(reply), 501) << reply;
    EXPECT_NE(reply.find("\"not_implemented\""), std::string::npos) << reply;
    EXPECT_NE(reply.find("transfer coding 'gzip' is not supported"), std::string::npos) << reply;
    EXPECT_EQ(responses(reply), 1u) << reply;
    EXPECT_EQ(get("/healthz").status, 200);
}

TEST_F(HostileRequests, ChunkedTwiceIs400AndWhatFollowsIsNotARequest) {
    startServer();
    for (const std::string& fields :
         {std::string("Transfer-Encoding: chunked, chunked\r\n"),
          std::string("Transfer-Encoding: chunked\r\nTransfer-Encoding: chunked\r\n")}) {
        bool closed = false;
        const std::string reply = exchange(
            port, "GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\n" + fields + "\r\n0\r\n\r\n" + kSmuggled,
            &closed);
        EXPECT_TRUE(closed);
        EXPECT_EQ(statusLineCode(reply), 400) << fields << reply;
        // Beast refuses some spellings itself; either way the answer names the field.
        EXPECT_NE(reply.find("Transfer-Encoding"), std::string::npos) << reply;
        EXPECT_EQ(responses(reply), 1u) << reply;
    }
    EXPECT_EQ(metric("mcvr_http_connections_closed_total{reason=\"bad_request\"}"), 2);
}

TEST_F(HostileRequests, ChunkedAloneIsStillRead) {
    startServer();
    bool closed = false;
    const std::string reply =
        exchange(port,
                 "GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\nTransfer-Encoding: Chunked\r\n"
                 "Connection: close\r\n\r\n0\r\n\r\n",
                 &closed);
    EXPECT_EQ(statusLineCode(reply), 200) << reply;
}

std::string upgrade(const std::string& target, const std::string& keyField) {
    return "GET " + target +
           " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: Upgrade\r\nUpgrade: websocket\r\n"
           "Sec-WebSocket-Version: 13\r\n" +
           keyField + "\r\n";
}

TEST_F(HostileRequests, AnUpgradeWithoutAProperKeyIs400) {
    startServer();
    const std::string good = "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n";
    for (const std::string target :
         {"/api/v1/volumes/blob/stream", "/api/v1/volumes/blob/render/ws"}) {
        for (const std::string& key :
             {std::string("Sec-WebSocket-Key: \r\n"), std::string(""),
              std::string("Sec-WebSocket-Key: not base64 at all!!!!!!\r\n"),
              std::string("Sec-WebSocket-Key: dGhlIHNhbXBsZQ==\r\n"), good + good}) {
            bool closed = false;
            const std::string reply = exchange(port, upgrade(target, key), &closed);
            EXPECT_EQ(statusLineCode(reply), 400) << target << " " << key << reply;
            EXPECT_NE(reply.find("Sec-WebSocket-Key"), std::string::npos) << reply;
        }
        RawConnection c(port);
        c.send(upgrade(target, good));
        const std::string reply = c.readUntilClosed(500ms);
        EXPECT_EQ(statusLineCode(reply), 101) << target << reply;
    }
}

}  // namespace
}  // namespace mcvr::test
