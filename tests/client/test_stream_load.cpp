// Several streaming clients at once on loopback, one of them slow, with a
// client that dies mid-stream and one that stops reading: every healthy
// client streams the whole cloud and gets the offline image, the broken
// ones are closed (by the server seeing the reset, by a timeout), and the
// server's per-stream queues stay within their window, as /metrics shows.

#include <future>
#include <thread>

#include <gtest/gtest.h>

#include "client/view_session.h"
#include "core/cloud/cloud_reader.h"
#include "tests/client/view_session_names.h"
#include "tests/client/ws_test_client.h"
#include "tests/server/server_fixture.h"

namespace mcvr::test {
namespace {

using namespace std::chrono_literals;

constexpr int kHealthy = 8;
// Frame payloads of at most this many bytes: the largest set-coded chunk
// (16K samples, about 30 KB) fits, and the queue bound below follows from it.
constexpr uint32_t kMaxFrameBytes = 256 * 1024;

Stream streamRequest() {
    Stream st;
    st.cloud.params = CloudParams{"blob", kCloudSamples};
    st.maxFrameBytes = kMaxFrameBytes;
    return st;
}

/// Reads until the first chunk frame; false when something else ends the stream.
bool readFirstFrame(RawStream& s) {
    for (;;) {
        bool binary = false;
        const std::string m = s.readRaw(&binary);
        if (binary) return true;
        const ServerMessage msg = parseServerMessage(m);
        if (!std::holds_alternative<Progress>(msg) &&
            !std::holds_alternative<CloudDescription>(msg))
            return false;
    }
}

class StreamLoad : public ServerFixture {
  protected:
    TempDir out;
};

TEST_F(StreamLoad, HealthyClientsFinishWhileOneDiesAndOneStopsReading) {
    server::HttpServerLimits limits = testLimits();
    limits.streamIdleTimeout = 2s;  // the ack deadline that ends the reader that stopped
    startServer(limits);
    const uint64_t window = limits.streamMaxUnackedFrames;

    // One client that stops reading after its request, one that dies after
    // its first frame; both start before the healthy ones and stay broken
    // while those stream.
    RawStream stalled(port, "blob");
    stalled.greet();
    stalled.sendText(serialize(ClientMessage{streamRequest()}));
    RawStream dying(port, "blob");
    dying.greet();
    dying.sendText(serialize(ClientMessage{streamRequest()}));
    ASSERT_TRUE(readFirstFrame(dying));
    dying.abort();

    std::vector<std::unique_ptr<client::ProgressiveView>> views;
    std::vector<std::future<client::SessionResult>> results;
    for (int i = 0; i < kHealthy; ++i) {
        client::ViewSettings v;
        v.size = {48, 40};
        v.view.azimuthDeg = 45.0 * i;
        v.outDir = out.path() / ("client" + std::to_string(i));
        views.push_back(std::make_unique<client::ProgressiveView>(v));
        client::StreamRequest r;
        r.url = client::StreamUrl::parse("http://127.0.0.1:" + std::to_string(port) +
                                         "/api/v1/volumes/blob");
        r.cloud = *streamRequest().cloud.params;
        r.maxFrameBytes = kMaxFrameBytes;
        r.targetIntervalMs = 20;
        r.timeout = 20s;
        // Client 0 is slow: it spends 30 ms on each frame before it reads the next.
        client::ViewSession::OnStatus slow;
        if (i == 0) slow = [](const client::StreamStatus&) { std::this_thread::sleep_for(30ms); };
        results.push_back(std::async(std::launch::async, [r, slow, &view = *views.back()] {
            return client::ViewSession(r, view, slow).run();
        }));
    }
    std::string cloud;
    for (int i = 0; i < kHealthy; ++i) {
        const client::SessionResult r = results[size_t(i)].get();
        EXPECT_EQ(r.reason, DoneReason::EndOfCloud);
        EXPECT_EQ(r.samples, kCloudSamples);
        EXPECT_EQ(r.reconnects, 0);
        cloud = r.cloud;
        const client::ProgressiveView& view = *views[size_t(i)];
        const PointCloud points = readCloud(cacheDir / "clouds" / (r.cloud + ".mcpc"));
        const Camera camera(points.header().volume, view.settings().view, view.settings().size);
        Accumulator offline(view.settings().size);
        offline.add(points.header(), points.positions(), camera);
        const auto a = view.accumulator().counts(), b = offline.counts();
        EXPECT_TRUE(std::equal(a.begin(), a.end(), b.begin(), b.end())) << "client " << i;
    }

    for (int i = 0; i < 100 && metric("mcvr_stream_sessions_open") > 0; ++i)
        std::this_thread::sleep_for(100ms);
    EXPECT_EQ(metric("mcvr_stream_sessions_open"), 0);
    // The reader that stopped is closed by a timeout (the ack deadline or the
    // WebSocket's unanswered ping), the client that died as reset by it.
    EXPECT_EQ(metric("mcvr_http_connections_closed_total{reason=\"timeout\"}"), 1);
    EXPECT_EQ(metric("mcvr_http_connections_closed_total{reason=\"client\"}"), 1);
    EXPECT_EQ(metric("mcvr_streams_done_total{reason=\"end_of_cloud\"}"), kHealthy);

    // Bounded queues: no stream had more than its window unacknowledged, the
    // bytes queued at once stayed within every stream's window of the
    // largest frames, and none are left.
    EXPECT_LE(metric("mcvr_stream_unacked_frames_peak"), double(window));
    EXPECT_GE(metric("mcvr_stream_unacked_frames_peak"), 1);
    const double bound = (kHealthy + 2) * double(window) * (kMaxFrameBytes + kFrameHeaderBytes);
    EXPECT_LE(metric("mcvr_stream_queued_bytes_peak"), bound);
    EXPECT_GT(metric("mcvr_stream_queued_bytes_peak"), 0);
    EXPECT_EQ(metric("mcvr_stream_queued_bytes"), 0);
    EXPECT_EQ(metric("mcvr_clouds_built_total"), 1);
    EXPECT_FALSE(cloud.empty());
}

}  // namespace
}  // namespace mcvr::test
