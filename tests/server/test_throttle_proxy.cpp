// The benchmarks' slow link (bench/throttle_proxy.h) between a real HTTP
// client and a real server on loopback: a download through it takes the
// time its rate and latency say, and the bytes are the server's.

#include <chrono>

#include "bench/throttle_proxy.h"
#include "tests/server/server_fixture.h"

namespace mcvr::test {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

class ThrottleProxyTest : public ServerFixture {};

TEST_F(ThrottleProxyTest, DownloadsTakeTheLinksTime) {
    startServer();
    const nlohmann::json ready = waitForCloud(
        "/api/v1/volumes/blob/cloud?samples=100000&seed=2&coding=plain&chunks=64K");
    ASSERT_EQ(ready["state"], "ready");
    const std::string path = ready["url"];
    const std::string direct = get(path).body;
    ASSERT_GT(direct.size(), 500000u);

    for (const double rate : {16e6, 64e6}) {
        bench::LinkShape shape;
        shape.bitsPerSecond = rate;
        shape.latency = 20ms;
        bench::ThrottleProxy proxy(port, shape);
        const auto start = Clock::now();
        const HttpReply reply = httpGet(proxy.port(), path);
        const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
        EXPECT_EQ(reply.status, 200);
        EXPECT_EQ(reply.body, direct);
        // A request one way, the response the other: two latencies, then
        // the bytes at the link's rate.
        const double expected = 2 * 0.020 + 8.0 * double(direct.size()) / rate;
        std::printf("link %.0f Mbit/s, 20 ms: %zu bytes in %.3f s (the link: %.3f s)\n", rate / 1e6,
                    direct.size(), seconds, expected);
        EXPECT_GT(seconds, 0.95 * expected);
        EXPECT_LT(seconds, 1.4 * expected + 0.1);  // thread wake-ups on a shared machine
        EXPECT_GE(proxy.bytesDown(), direct.size());
    }
}

}  // namespace
}  // namespace mcvr::test
