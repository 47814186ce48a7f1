// What must not hurt the server: garbage bytes, oversized headers and
// bodies, slowloris-style partial requests, idle connections, more
// connections than the limit, a shutdown during a download, and the signals
// that stop the real executable.

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>

#include "tests/server/server_fixture.h"
#include "tests/support/child_process.h"

namespace mcvr::test {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;

int statusLineCode(const std::string& reply) {
    if (reply.rfind("HTTP/1.1 ", 0) != 0) return 0;
    return std::atoi(reply.c_str() + 9);
}

using Robustness = ServerFixture;

TEST_F(Robustness, GarbageBytesGet400AndTheServerCarriesOn) {
    startServer();
    for (const std::string& garbage :
         {std::string("\x16\x03\x01\x02\x00\x01\x00\x01\xfc\x03\x03", 11) + "\r\n\r\n",
          std::string("NOT A REQUEST AT ALL\r\n\r\n"),
          std::string("GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: -5\r\n\r\n"),
          std::string("GET /healthz HTTP/1.1\r\nBad Header Line\r\n\r\n")}) {
        RawConnection c(port);
        c.send(garbage);
        bool closed = false;
        const std::string reply = c.readUntilClosed(3s, &closed);
        EXPECT_TRUE(closed);
        EXPECT_EQ(statusLineCode(reply), 400) << reply;
        EXPECT_NE(reply.find("\"bad_request\""), std::string::npos);
    }
    EXPECT_EQ(get("/healthz").status, 200);
    EXPECT_EQ(metric("mcvr_http_connections_closed_total{reason=\"bad_request\"}"), 4);
}

TEST_F(Robustness, OversizedHeaderGets431AndOversizedBody413) {
    startServer();
    {
        RawConnection c(port);
        c.send("GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Big: " + std::string(20000, 'a') +
               "\r\n\r\n");
        const std::string reply = c.readUntilClosed(3s);
        EXPECT_EQ(statusLineCode(reply), 431) << reply.substr(0, 200);
    }
    {
        RawConnection c(port);
        c.send("POST /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: 10000000\r\n\r\n");
        const std::string reply = c.readUntilClosed(3s);
        EXPECT_EQ(statusLineCode(reply), 413) << reply;
        EXPECT_NE(reply.find("\"body_too_large\""), std::string::npos);
    }
    EXPECT_EQ(get("/healthz").status, 200);
    EXPECT_EQ(metric("mcvr_http_connections_closed_total{reason=\"header_too_large\"}"), 1);
    EXPECT_EQ(metric("mcvr_http_connections_closed_total{reason=\"body_too_large\"}"), 1);
}

TEST_F(Robustness, SlowlorisPartialRequestIsClosedByTheReadTimeout) {
    startServer();
    RawConnection slow(port);
    const auto start = std::chrono::steady_clock::now();
    slow.send("GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\n");
    // Trickle a header byte now and then, never finishing the request.
    bool closed = false;
    for (int i = 0; i < 20 && !closed; ++i) {
        boost::system::error_code ec;
        net::write(slow.socket(), net::buffer(std::string("X-A: b\r\n")), ec);
        slow.readUntilClosed(100ms, &closed);
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EXPECT_TRUE(closed);
    EXPECT_LT(seconds, 1.5);  // the read timeout is 0.4 s
    EXPECT_EQ(get("/healthz").status, 200);
    EXPECT_EQ(metric("mcvr_http_connections_closed_total{reason=\"timeout\"}"), 1);
    EXPECT_TRUE(logHas("read timeout"));
}

TEST_F(Robustness, IdleConnectionIsClosedByTheIdleTimeout) {
    startServer();
    RawConnection idle(port);
    idle.send("GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n");  // one request, then silence
    bool closed = false;
    const auto start = std::chrono::steady_clock::now();
    const std::string reply = idle.readUntilClosed(4s, &closed);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EXPECT_EQ(statusLineCode(reply), 200);
    EXPECT_TRUE(closed);
    EXPECT_GT(seconds, 1.2);  // kept alive for the idle timeout of 1.5 s ...
    EXPECT_LT(seconds, 3.0);  // ... and no longer
    EXPECT_TRUE(logHas("idle timeout"));
}

TEST_F(Robustness, PipelinedRequestsAreAnsweredInOrder) {
    startServer();
    RawConnection c(port);
    c.send(
        "GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\nGET /api/v1/volumes/cube "
        "HTTP/1.1\r\nHost: "
        "127.0.0.1\r\n\r\n"
        "GET /nothing HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n");
    const std::string reply = c.readUntilClosed(3s);
    const size_t a = reply.find("HTTP/1.1 200"), b = reply.find("\"cube\""),
                 d = reply.find("HTTP/1.1 404");
    EXPECT_TRUE(a != std::string::npos && b != std::string::npos && d != std::string::npos);
    EXPECT_LT(a, b);
    EXPECT_LT(b, d);
}

TEST_F(Robustness, ConnectionsOverTheLimitGet503) {
    server::HttpServerLimits limits = testLimits();
    limits.maxConnections = 3;
    limits.reserveConnections = 0;  // test_client_shares has the reserve's tests
    startServer(limits);
    std::vector<std::unique_ptr<RawConnection>> held;
    for (int i = 0; i < 3; ++i) held.push_back(std::make_unique<RawConnection>(port));
    // The kernel hands connections to accept() in the order they came, so
    // these three are the server's before the next one.
    std::this_thread::sleep_for(100ms);
    RawConnection extra(port);
    const std::string reply = extra.readUntilClosed(3s);
    EXPECT_EQ(statusLineCode(reply), 503) << reply;
    EXPECT_NE(reply.find("too_many_connections"), std::string::npos);
    held.clear();
    HttpReply r;
    for (int i = 0; i < 100; ++i) {  // the held connections close, and room comes back
        r = get("/healthz");
        if (r.status == 200) break;
        std::this_thread::sleep_for(20ms);
    }
    EXPECT_EQ(r.status, 200);
}

TEST_F(Robustness, ShutdownFinishesTheDownloadInFlight) {
    startServer();
    const json ready = waitForCloud(
        "/api/v1/volumes/blob/cloud?samples=2M&coding=plain&chunks=64K");  // 6 bytes a sample
    const uint64_t size = ready["bytes"];
    ASSERT_GT(size, 8u << 20);  // larger than socket buffers: still being written at stop()
    RawConnection reader(port);
    int small = 16384;
    setsockopt(reader.socket().native_handle(), SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
    reader.send("GET " + ready["url"].get<std::string>() + " HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n");
    std::this_thread::sleep_for(100ms);
    std::thread stopper([&] { server->stop(); });
    // New connections are refused at once while the download goes on.
    std::this_thread::sleep_for(100ms);
    EXPECT_THROW(httpGet(port, "/healthz"), std::exception);
    bool closed = false;
    const std::string reply = reader.readUntilClosed(10s, &closed);
    stopper.join();
    EXPECT_TRUE(closed);
    const size_t bodyStart = reply.find("\r\n\r\n");
    ASSERT_NE(bodyStart, std::string::npos);
    EXPECT_EQ(statusLineCode(reply), 200);
    EXPECT_EQ(reply.size() - bodyStart - 4, size);  // every byte arrived
}

// ---- the executable --------------------------------------------------------

Child startServe(const std::vector<std::string>& args) {
    return startChild(MCVR_SERVER_EXE, args);
}

class ServeCommand : public ServerFixture, public ::testing::WithParamInterface<int> {};

TEST_P(ServeCommand, ServesThenStopsOnSignalWithExitCodeZero) {
    Child child = startServe(
        {"serve", "--data", dataDir.string(), "--cache", cacheDir.string(), "--port", "0"});
    const std::string listening = readLineWith(child.err, "\"listening\"");
    ASSERT_FALSE(listening.empty());
    const json j = json::parse(listening);
    EXPECT_EQ(j["address"], "127.0.0.1");  // loopback unless told otherwise
    EXPECT_EQ(j["volumes"], 2);
    const uint16_t childPort = j["port"];
    EXPECT_EQ(httpGet(childPort, "/healthz").status, 200);
    const std::string logged = readLineWith(child.err, "\"request\"");
    const json line = json::parse(logged);
    for (const char* field : {"time", "remote", "method", "target", "status", "bytes", "ms"})
        EXPECT_TRUE(line.contains(field)) << field << " missing from " << logged;
    EXPECT_EQ(line["target"], "/healthz");
    kill(child.pid, GetParam());
    EXPECT_FALSE(readLineWith(child.err, "\"stopped\"").empty());
    EXPECT_EQ(waitExit(child.pid, 10s), 0);
    std::fclose(child.err);
}

INSTANTIATE_TEST_SUITE_P(Signals, ServeCommand, ::testing::Values(SIGTERM, SIGINT));

TEST(ServeCommandOptions, RefusesAMissingDataFolder) {
    Child child = startServe({"serve", "--data", "/nonexistent/mcvr-data", "--port", "0"});
    const std::string error = readLineWith(child.err, "nonexistent");
    EXPECT_NE(error.find("not a readable folder"), std::string::npos) << error;
    EXPECT_EQ(waitExit(child.pid, 10s), 2);
    std::fclose(child.err);
}

}  // namespace
}  // namespace mcvr::test
