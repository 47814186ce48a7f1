// Units of the stream's two ends that need no network: the client's URL
// parsing and the server's rate control.

#include <gtest/gtest.h>

#include "client/stream_url.h"
#include "core/util/error.h"
#include "server/stream/rate_control.h"

namespace mcvr::test {
namespace {

using client::StreamUrl;

TEST(StreamUrl, ParsesHostPortAndVolume) {
    const StreamUrl u = StreamUrl::parse("http://127.0.0.1:8080/api/v1/volumes/engine");
    EXPECT_EQ(u.host, "127.0.0.1");
    EXPECT_EQ(u.port, 8080);
    EXPECT_EQ(u.volume, "engine");
    EXPECT_EQ(u.streamTarget(), "/api/v1/volumes/engine/stream");
    EXPECT_EQ(StreamUrl::parse("http://example.org/api/v1/volumes/a.b/").port, 80);
    const StreamUrl v6 = StreamUrl::parse("http://[::1]:9000/api/v1/volumes/x");
    EXPECT_EQ(v6.host, "::1");
    EXPECT_EQ(v6.port, 9000);
    EXPECT_EQ(v6.authority(), "[::1]:9000");
}

TEST(StreamUrl, HttpsAndWssAreTlsWithPort443ByDefault) {
    const StreamUrl s = StreamUrl::parse("https://example.org/api/v1/volumes/engine");
    EXPECT_TRUE(s.secure);
    EXPECT_EQ(s.port, 443);
    EXPECT_EQ(s.origin(), "https://example.org:443");
    const StreamUrl w = StreamUrl::parse("wss://[::1]:9443/api/v1/volumes/x");
    EXPECT_TRUE(w.secure);
    EXPECT_EQ(w.port, 9443);
    EXPECT_EQ(w.host, "::1");
    const StreamUrl p = StreamUrl::parse("ws://h/api/v1/volumes/x");
    EXPECT_FALSE(p.secure);
    EXPECT_EQ(p.port, 80);
    EXPECT_FALSE(StreamUrl::parse("http://h/api/v1/volumes/x").secure);
}

TEST(StreamUrl, RefusesWhatIsNotAVolumeUrl) {
    for (const char* bad : {"ftp://h/api/v1/volumes/x", "http://h", "http://h:0/api/v1/volumes/x",
                            "http://h:99999/api/v1/volumes/x", "http://h/api/v2/volumes/x",
                            "http://h/api/v1/volumes/", "http://h/api/v1/volumes/.hidden",
                            "http:///api/v1/volumes/x"})
        EXPECT_THROW(StreamUrl::parse(bad), ArgumentError) << bad;
}

using Clock = server::RateControl::Clock;

TEST(RateControl, FirstFrameWaitsForAnAckThenFramesFollowTheGoodput) {
    server::RateControl rate(250.0);
    EXPECT_FALSE(rate.frameBytes());
    // A link of 1 MB/s: frames of 100 KB acknowledged every 100 ms.
    const Clock::time_point t0 = Clock::now();
    uint64_t seq = 0;
    for (int i = 0; i < 30; ++i) {
        const auto sent = t0 + std::chrono::milliseconds(100 * i);
        rate.sent(seq, 100000, sent);
        rate.acked(seq++, sent + std::chrono::milliseconds(100));
    }
    ASSERT_TRUE(rate.frameBytes());
    EXPECT_NEAR(rate.goodput(), 1e6, 1e3);
    // 250 ms at 1 MB/s, within the 4x growth cap of the 100 KB frames.
    EXPECT_NEAR(*rate.frameBytes(), 250000.0, 1000.0);
    EXPECT_EQ(rate.unacked(), 0u);
}

TEST(RateControl, GrowthIsCappedAndAcksOfSeveralFramesCountOnce) {
    server::RateControl rate(1000.0);
    const Clock::time_point t0 = Clock::now();
    rate.sent(0, 1000, t0);
    rate.sent(1, 1000, t0);
    EXPECT_EQ(rate.unacked(), 2u);
    // One ack for both, 1 ms later: 2 MB/s, but the next frame may only
    // grow to 4x the largest sent.
    rate.acked(1, t0 + std::chrono::milliseconds(1));
    EXPECT_NEAR(rate.goodput(), 2e6, 1e3);
    EXPECT_DOUBLE_EQ(*rate.frameBytes(), 4000.0);
    EXPECT_EQ(rate.unacked(), 0u);
    rate.acked(7, t0 + std::chrono::milliseconds(2));  // never sent: ignored
    EXPECT_NEAR(rate.goodput(), 2e6, 1e3);
}

}  // namespace
}  // namespace mcvr::test
