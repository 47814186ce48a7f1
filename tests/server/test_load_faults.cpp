// Load and faults on loopback: 200 idle, slowloris, slow-reading and
// half-closed connections held open at once while a normal client downloads
// a cloud. The server's memory stays bounded, the normal client's throughput
// stays within 20 % of an unloaded run, and every abusive connection is
// closed by a timeout or by the server seeing it end, with the reason in
// the log and in /metrics.

#include <sys/socket.h>

#include <algorithm>
#include <fstream>
#include <memory>

#include "tests/server/server_fixture.h"

namespace mcvr::test {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

/// Resident memory of this process now (the server runs inside it), in MiB.
double residentMiB() {
    std::ifstream status("/proc/self/status");
    for (std::string line; std::getline(status, line);)
        if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
    return -1;
}

double medianOf(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

/// 200 abusive connections: idle, slowloris, slow readers and half-closed.
struct Abusers {
    std::vector<std::unique_ptr<RawConnection>> idle, slowloris, slowReaders, halfClosed;

    Abusers(uint16_t port, const std::string& cloudPath) {
        for (int i = 0; i < 60; ++i) idle.push_back(std::make_unique<RawConnection>(port));
        for (int i = 0; i < 60; ++i) {
            slowloris.push_back(std::make_unique<RawConnection>(port));
            slowloris.back()->send("GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Slow: ");
        }
        for (int i = 0; i < 60; ++i) {
            // Never read: once both sockets' buffers are full the server's
            // writes stall. A receive buffer of a slow link's size keeps the
            // kernel from absorbing megabytes for each; below loopback's
            // 64 KiB segments the window would not reopen, nor the server's
            // close reach the test.
            slowReaders.push_back(std::make_unique<RawConnection>(port, 128 * 1024));
            slowReaders.back()->send("GET " + cloudPath + " HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n");
        }
        for (int i = 0; i < 20; ++i) {
            halfClosed.push_back(std::make_unique<RawConnection>(port));
            halfClosed.back()->socket().shutdown(net::ip::tcp::socket::shutdown_send);
        }
    }
};

class LoadAndFaults : public ServerFixture {
  protected:
    /// MB/s of each of `n` whole downloads of `path`.
    std::vector<double> downloadRates(const std::string& path, size_t bytes, int n) {
        std::vector<double> rates;
        for (int i = 0; i < n; ++i) {
            const auto start = Clock::now();
            const HttpReply r = get(path);
            const double s = std::chrono::duration<double>(Clock::now() - start).count();
            EXPECT_EQ(r.status, 200);
            EXPECT_EQ(r.body.size(), bytes);
            rates.push_back(double(bytes) / s / 1e6);
        }
        return rates;
    }
};

TEST_F(LoadAndFaults, AbusiveConnectionsCostNeitherMemoryNorThroughput) {
    // Timeouts long enough that every abusive connection is still open while
    // the normal client is measured, short enough for a test.
    server::HttpServerLimits limits = testLimits();
    limits.idleTimeout = 6s;
    limits.readTimeout = 4s;
    limits.writeTimeout = 4s;
    // Every connection here is 127.0.0.1's: this test is of the timeouts,
    // test_connection_flood of the per-client shares.
    limits.clientConnections = 0;
    startServer(limits);
    const nlohmann::json ready = waitForCloud(
        "/api/v1/volumes/blob/cloud?samples=4M&seed=9&coding=plain&chunks=64K");  // 24 MB
    ASSERT_EQ(ready["state"], "ready");
    const std::string path = ready["url"];
    const size_t bytes = ready["bytes"];
    downloadRates(path, bytes, 2);  // the file into the page cache

    // Rounds of downloads alone and beside the abusers, interleaved so that
    // the machine's own drift falls on both; the best of each side, since
    // other work on a shared machine only ever slows a download.
    std::vector<double> alone, beside;
    double before = 0, during = 0;
    std::unique_ptr<Abusers> abusers;
    for (int round = 0; round < 4; ++round) {
        abusers.reset();  // closed by the client: the server sees them end
        std::this_thread::sleep_for(200ms);
        for (double r : downloadRates(path, bytes, 3)) alone.push_back(r);
        before = residentMiB();
        abusers = std::make_unique<Abusers>(port, path);
        std::this_thread::sleep_for(300ms);  // accepted, the readers' buffers full
        for (double r : downloadRates(path, bytes, 3)) beside.push_back(r);
        during = std::max(during, residentMiB());
    }
    const double unloaded = *std::max_element(alone.begin(), alone.end());
    const double loaded = *std::max_element(beside.begin(), beside.end());
    std::printf(
        "normal client: %.0f MB/s alone, %.0f MB/s beside 200 abusive connections "
        "(%.2f x; medians %.0f and %.0f); resident memory %.1f MiB before, %.1f MiB "
        "with them\n",
        unloaded, loaded, loaded / unloaded, medianOf(alone), medianOf(beside), before, during);
    EXPECT_GT(loaded, 0.8 * unloaded);
    EXPECT_LT(during - before, 64.0) << "200 connections must not cost more than 64 MiB";
    auto& [idle, slowloris, slowReaders, halfClosed] = *abusers;

    // Every one is closed by the server: the read timeout ends the slowloris
    // requests, the idle timeout the silent ones, the write timeout the
    // readers that stopped reading, and the end of input the half-closed.
    auto closedWithin = [](RawConnection& c, std::chrono::milliseconds limit) {
        bool closed = false;
        c.readUntilClosed(limit, &closed);
        return closed;
    };
    for (auto* group : {&halfClosed, &slowloris, &idle})
        for (auto& c : *group) EXPECT_TRUE(closedWithin(*c, 8s));
    int readersClosed = 0;
    for (auto& c : slowReaders) {
        // Read nothing until the write timeout has passed, then drain what
        // the kernel still holds up to the server's end of the stream.
        std::this_thread::sleep_for(readersClosed == 0 ? 4500ms : 0ms);
        if (closedWithin(*c, 20s)) ++readersClosed;
    }
    EXPECT_EQ(readersClosed, 60);
    EXPECT_GE(metric("mcvr_http_connections_closed_total{reason=\"timeout\"}"), 180);
    EXPECT_GE(metric("mcvr_http_connections_closed_total{reason=\"client\"}"), 20);
    EXPECT_TRUE(logHas("\"closed\":\"timeout\""));
    EXPECT_TRUE(logHas("the client stopped reading its response"));
    EXPECT_LE(metric("mcvr_http_connections_open"), 1);  // the /metrics request itself
}

}  // namespace
}  // namespace mcvr::test
