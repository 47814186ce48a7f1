// The WebSocket stream end to end: a real server on loopback, the real
// client library, and the offline renderer's accumulation as the reference.

#include <future>
#include <thread>

#include <gtest/gtest.h>

#include "client/view_session.h"
#include "core/cloud/cloud_reader.h"
#include "core/image/image_io.h"
#include "tests/client/view_session_names.h"
#include "tests/client/ws_test_client.h"
#include "tests/server/server_fixture.h"

namespace mcvr::test {
namespace {

// The test cloud comes in chunks of 4K doubling to 16K: 66 chunks.
constexpr uint64_t kChunk = 65536;

/// Where the stream of the test cloud ends for a budget of `n` samples.
uint64_t endFor(uint64_t n) {
    return wholeChunkEnd(kCloudSamples, n);
}

/// Asks the raw peer's server for the blob's test cloud from `firstSample`.
void requestCloud(RawStream& s, uint64_t firstSample = 0) {
    Stream st;
    st.cloud.params = CloudParams{"blob", kCloudSamples};
    st.firstSample = firstSample;
    s.sendText(serialize(ClientMessage{st}));
}

/// The next message that is not "progress".
ServerMessage afterProgress(RawStream& s) {
    ServerMessage m = s.readMessage();
    while (std::holds_alternative<Progress>(m)) m = s.readMessage();
    return m;
}

/// The first message after progress that `st` is answered with on `s`, a
/// new connection to the blob's server.
ServerMessage answerTo(RawStream& s, const Stream& st) {
    s.greet();
    s.sendText(serialize(ClientMessage{st}));
    return afterProgress(s);
}

class StreamTest : public ServerFixture {
  protected:
    ViewSettings settings(const std::string& dir, double azimuth = 30.0) {
        ViewSettings v;
        v.size = {64, 48};
        v.view.azimuthDeg = azimuth;
        v.view.elevationDeg = 20.0;
        v.outDir = out.path() / dir;
        return v;
    }

    /// A request to the fixture's server, or to `at` when given.
    StreamRequest request(StopRule stop, uint16_t at = 0) {
        StreamRequest r;
        r.url = client::StreamUrl::parse("http://127.0.0.1:" + std::to_string(at ? at : port) +
                                         "/api/v1/volumes/blob");
        r.cloud.volume = "blob";
        r.cloud.samples = kCloudSamples;
        r.stop = stop;
        r.targetIntervalMs = 20;
        r.timeout = std::chrono::seconds(10);
        return r;
    }

    SessionResult run(const StreamRequest& r, ProgressiveView& view) {
        return ViewSession(r, view).run();
    }

    /// The offline renderer's counts of the first `samples` of the cloud.
    Accumulator offline(const std::string& hash, uint64_t samples, const ViewSettings& v) {
        const PointCloud cloud = readCloud(cacheDir / "clouds" / (hash + ".mcpc"), samples);
        EXPECT_EQ(cloud.size(), samples);
        const Camera camera(cloud.header().volume, v.view, v.size);
        Accumulator acc(v.size);
        acc.add(cloud.header(), cloud.positions(), camera);
        return acc;
    }

    void expectSameImage(const ProgressiveView& view, const Accumulator& reference) {
        const auto a = view.accumulator().counts(), b = reference.counts();
        EXPECT_EQ(view.accumulator().total(), reference.total());
        ASSERT_EQ(a.size(), b.size());
        EXPECT_TRUE(std::equal(a.begin(), a.end(), b.begin())) << "counts differ";
    }

    TempDir out;
};

TEST_F(StreamTest, FinalImageEqualsOfflineRenderOfTheSamePrefix) {
    startServer();
    const ViewSettings v = settings("a");
    ProgressiveView view(v);
    // 300000 samples round up to a whole chunk: 4K + 8K + 18 * 16K.
    const SessionResult r = run(request(SampleCountStop{300000}), view);
    EXPECT_EQ(r.reason, DoneReason::StopRuleMet);
    EXPECT_EQ(r.samples, endFor(300000));
    EXPECT_EQ(r.samples, 307200u);
    EXPECT_EQ(r.reconnects, 0);
    EXPECT_GE(r.frames, 2u);  // the first frame is one chunk
    ASSERT_EQ(r.cloud.size(), 32u);
    const Accumulator reference = offline(r.cloud, r.samples, v);
    expectSameImage(view, reference);

    // The float image on disk is the offline intensity, value for value.
    view.writeFinal();
    const ImageData<float> exr = readImageFloat((v.outDir / "final.exr").string());
    const std::vector<float> expected = reference.intensity();
    ASSERT_EQ(exr.data.size(), expected.size());
    EXPECT_EQ(exr.data, expected);
    EXPECT_TRUE(std::filesystem::exists(v.outDir / "frames.csv"));
    EXPECT_NE(firstFrameFile(v.outDir), "");

    EXPECT_EQ(metric("mcvr_streams_total"), 1);
    EXPECT_EQ(metric("mcvr_stream_samples_total"), double(r.samples));
    EXPECT_EQ(metric("mcvr_streams_done_total{reason=\"stop_rule\"}"), 1);
    // The bytes of the cloud file's chunks the stream needed, and a header a frame.
    CloudReader file(cacheDir / "clouds" / (r.cloud + ".mcpc"));
    uint64_t chunkBytes = 0;
    while (file.samplesRead() < r.samples && file.next()) chunkBytes += file.lastChunkBytes();
    EXPECT_EQ(metric("mcvr_stream_bytes_sent_total"),
              double(chunkBytes + r.frames * kFrameHeaderBytes));
    EXPECT_LT(chunkBytes, r.samples * 6);  // set-coded: fewer than 16-bit positions take
    EXPECT_TRUE(logHas("\"event\":\"stream_done\""));
}

TEST_F(StreamTest, WholeCloudEndsAtEndOfCloud) {
    startServer();
    const ViewSettings v = settings("b");
    ProgressiveView view(v);
    const SessionResult r = run(request(SampleCountStop{kMaxSamples}), view);
    EXPECT_EQ(r.reason, DoneReason::EndOfCloud);
    EXPECT_EQ(r.samples, kCloudSamples);
    expectSameImage(view, offline(r.cloud, r.samples, v));
}

TEST_F(StreamTest, ResumesAfterTheServerDropsTheConnection) {
    server::HttpServerLimits limits = testLimits();
    limits.dropStreamAfterFrames = 2;
    startServer(limits);
    const ViewSettings v = settings("c", 75.0);
    ProgressiveView view(v);
    StreamRequest req = request(SampleCountStop{kMaxSamples});
    req.maxReconnects = 3;
    const SessionResult r = run(req, view);
    EXPECT_EQ(r.reason, DoneReason::EndOfCloud);
    EXPECT_EQ(r.samples, kCloudSamples);
    EXPECT_GE(r.reconnects, 1);
    // Every sample once: the counts are those of the whole cloud.
    expectSameImage(view, offline(r.cloud, r.samples, v));
    EXPECT_GE(metric("mcvr_http_connections_closed_total{reason=\"fault\"}"), 1);
    // Frames written into a connection that then broke are sent again.
    EXPECT_GE(metric("mcvr_stream_samples_total"), double(kCloudSamples));
}

TEST_F(StreamTest, SeveralClientsAtOnce) {
    startServer();
    constexpr int kClients = 4;
    std::vector<std::unique_ptr<ProgressiveView>> views;
    std::vector<std::future<SessionResult>> results;
    for (int i = 0; i < kClients; ++i) {
        views.push_back(
            std::make_unique<ProgressiveView>(settings("multi" + std::to_string(i), 20.0 * i)));
        const uint64_t stop = (uint64_t(i) + 3) * kChunk;
        results.push_back(std::async(std::launch::async, [&, i, stop] {
            return ViewSession(request(SampleCountStop{stop}), *views[size_t(i)]).run();
        }));
    }
    for (int i = 0; i < kClients; ++i) {
        const SessionResult r = results[size_t(i)].get();
        EXPECT_EQ(r.samples, endFor((uint64_t(i) + 3) * kChunk));
        expectSameImage(*views[size_t(i)],
                        offline(r.cloud, r.samples, views[size_t(i)]->settings()));
    }
    // One cloud, built once for all of them (single flight).
    EXPECT_EQ(metric("mcvr_clouds_built_total"), 1);
    EXPECT_EQ(metric("mcvr_streams_total"), kClients);
    EXPECT_EQ(metric("mcvr_stream_sessions_open"), 0);
}

TEST_F(StreamTest, ServerAnswersAnotherVersionWithVersionMismatchAndCloses) {
    startServer();
    RawStream s(port, "blob");
    s.hello(kProtocolVersion + 1);
    const ServerMessage m = s.readMessage();
    const auto* mismatch = std::get_if<VersionMismatch>(&m);
    ASSERT_NE(mismatch, nullptr) << messageType(m);
    EXPECT_EQ(mismatch->clientProtocol, kProtocolVersion + 1);
    EXPECT_EQ(mismatch->maxProtocol, kProtocolVersion);
    EXPECT_FALSE(mismatch->message.empty());
    EXPECT_TRUE(s.closedByServer());
}

// A server of another version, for the client's side of the mismatch.
TEST_F(StreamTest, ClientReportsAServerOfAnotherVersionClearly) {
    boost::asio::io_context io;
    boost::asio::ip::tcp::acceptor acceptor(io, {boost::asio::ip::make_address("127.0.0.1"), 0});
    const uint16_t fakePort = acceptor.local_endpoint().port();
    std::thread fake([&] {
        boost::beast::websocket::stream<boost::asio::ip::tcp::socket> ws(acceptor.accept());
        ws.accept();
        boost::beast::flat_buffer buffer;
        ws.read(buffer);
        VersionMismatch reply{kProtocolVersion, kProtocolVersion + 1, kProtocolVersion + 1,
                              "this server speaks a newer protocol: upgrade the client"};
        ws.write(boost::asio::buffer(serialize(ServerMessage{reply})));
        boost::beast::error_code ec;
        ws.close(boost::beast::websocket::close_code::normal, ec);
    });
    ProgressiveView view(settings("v"));
    const StreamRequest r = request(SampleCountStop{kChunk}, fakePort);
    std::string what;
    try {
        run(r, view);
    } catch (const ProtocolError& e) {
        what = e.what();
    } catch (const std::exception& e) {
        ADD_FAILURE() << "not a ProtocolError: " << e.what();
    }
    fake.join();
    const std::string newer = std::to_string(kProtocolVersion + 1);
    EXPECT_NE(what.find("protocol " + newer + ".." + newer), std::string::npos) << what;
    EXPECT_NE(what.find("upgrade the client"), std::string::npos) << what;
}

TEST_F(StreamTest, ClientReportsAServerThatIsDown) {
    uint16_t freePort = 0;
    {
        boost::asio::io_context io;
        boost::asio::ip::tcp::acceptor a(io, {boost::asio::ip::make_address("127.0.0.1"), 0});
        freePort = a.local_endpoint().port();
    }
    ProgressiveView view(settings("down"));
    EXPECT_THROW(run(request(SampleCountStop{kChunk}, freePort), view), client::ConnectFailed);
}

TEST_F(StreamTest, MalformedMessagesGetAnErrorAndTheServerCarriesOn) {
    startServer();
    auto expectError = [](RawStream& s, ErrorCode code) {
        const ServerMessage m = s.readMessage();
        const auto* e = std::get_if<ErrorMessage>(&m);
        ASSERT_NE(e, nullptr) << messageType(m);
        EXPECT_EQ(e->code, code) << e->message;
    };
    // Errors about the connection itself: the error, then the close.
    const struct {
        bool greet;
        bool binary;
        std::string bytes;
        ErrorCode code;
    } closing[] = {
        {false, false, "{\"type\": \"stream\"}", ErrorCode::BadMessage},  // before hello
        {false, false, "not json at all", ErrorCode::BadMessage},
        {true, true, "MCVF and more", ErrorCode::BadMessage},
        {true, false, "{\"type\": \"pause\", \"pad\": \"" + std::string(100000, 'x') + "\"}",
         ErrorCode::LimitExceeded},
    };
    for (const auto& c : closing) {
        RawStream s(port, "blob");
        if (c.greet) s.greet();
        c.binary ? s.sendBinary(c.bytes) : s.sendText(c.bytes);
        expectError(s, c.code);
        EXPECT_TRUE(s.closedByServer()) << c.bytes.substr(0, 40);
    }
    {
        // Well formed but not valid now: an error, and the connection stays.
        RawStream s(port, "blob");
        s.greet();
        s.sendText(serialize(ClientMessage{Ack{3, 0, 0}}));
        expectError(s, ErrorCode::BadRequest);
        s.sendText(serialize(ClientMessage{Pause{}}));
        expectError(s, ErrorCode::BadRequest);
        requestCloud(s, 12345);  // not a chunk boundary
        const ServerMessage m = afterProgress(s);
        ASSERT_TRUE(std::holds_alternative<ErrorMessage>(m)) << messageType(m);
        EXPECT_EQ(std::get<ErrorMessage>(m).code, ErrorCode::BadRequest);
    }
    EXPECT_GE(metric("mcvr_stream_errors_total{code=\"bad_message\"}"), 3);
    EXPECT_EQ(metric("mcvr_stream_errors_total{code=\"limit_exceeded\"}"), 1);
    // The server still streams to a well-behaved client.
    ProgressiveView view(settings("after"));
    const SessionResult r = run(request(SampleCountStop{kChunk}), view);
    EXPECT_EQ(r.samples, endFor(kChunk));
}

// A client that never reads while its own messages pile up answers behind
// a frame the server is still writing: the server must close it for the
// queue's limit without dropping the message in flight (its write still
// reads the buffers, and its completion pops it), count every frame byte it
// held back out of the metrics, and carry on.
TEST_F(StreamTest, AClientThatDoesNotReadIsClosedWhileAWriteIsInFlight) {
    // A round whose frames all fit in the sender's socket buffer (it grows
    // up to 4 MB) has its errors written, not queued, and ends when no ack
    // comes: soon, with this idle timeout.
    server::HttpServerLimits limits = testLimits();
    limits.streamIdleTimeout = std::chrono::seconds(2);
    startServer(limits);
    // Plain 64K-sample chunks: each frame is 393 KB, far more than the
    // stalled peer's socket buffers take, so the first write stays in flight.
    const nlohmann::json ready =
        waitForCloud("/api/v1/volumes/blob/cloud?samples=1M&coding=plain&chunks=64K");
    ASSERT_EQ(ready["state"], "ready");
    // The overflow lands on a write in flight in some rounds only, and on
    // one whose completion is already due in fewer still (where clearing
    // the whole queue freed its buffers and popped an empty deque: a double
    // free in about one round of ten); twenty rounds nearly always find it.
    constexpr int kRounds = 20;
    for (int round = 0; round < kRounds; ++round) {
        SCOPED_TRACE(round);
        RawStream s(port, "blob", 4096);
        s.greet();
        Stream st;
        st.cloud.id = CloudId::fromHex(ready["hash"].get<std::string>());
        s.sendText(serialize(ClientMessage{st}));
        ASSERT_TRUE(std::holds_alternative<CloudDescription>(afterProgress(s)));
        // Acks of frames never sent: each answered by a bad_request error
        // that does not close, queued behind the frames. The server may
        // close before the last of them: sending then fails.
        bool closed = false;
        try {
            for (int i = 0; i < 200; ++i) s.sendText(serialize(ClientMessage{Ack{999, 0, 0}}));
        } catch (const boost::system::system_error&) {
            closed = true;
        }
        for (int i = 0; i < 400 && !closed; ++i) {
            bool binary = false;
            try {
                s.readRaw(&binary);
            } catch (const boost::system::system_error& e) {
                closed = e.code() != boost::asio::error::would_block &&
                         e.code() != boost::asio::error::try_again;
            }
        }
        EXPECT_TRUE(closed) << "the server did not close a client that does not read";
    }
    const char* limit = "mcvr_http_connections_closed_total{reason=\"limit\"}";
    const char* timeout = "mcvr_http_connections_closed_total{reason=\"timeout\"}";
    const auto closes = [&] {
        return std::max(0.0, metric(limit)) + std::max(0.0, metric(timeout));
    };
    for (int i = 0; i < 300 && (closes() < kRounds || metric("mcvr_stream_queued_bytes") != 0); ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    EXPECT_EQ(closes(), kRounds);
    // Most rounds overflow the queue behind a frame in flight (17 to 20 of
    // 20 in our runs); the rest end by the ack timeout.
    EXPECT_GE(metric(limit), kRounds / 4);
    EXPECT_TRUE(logHas("the client does not read its messages"));
    EXPECT_EQ(metric("mcvr_stream_queued_bytes"), 0) << "frame bytes still counted as queued";
    // The server still streams to a well-behaved client.
    ProgressiveView view(settings("after"));
    const SessionResult r = run(request(SampleCountStop{kChunk}), view);
    EXPECT_EQ(r.samples, endFor(kChunk));
}

// A `stream` with cloud fields of a later version, sent on a connection
// of `version`: welcomed in that version, then refused naming the version
// the fields need.
void expectRefusedBelowItsVersion(uint16_t port, const Stream& st, int version,
                                  const std::string& needs) {
    RawStream s(port, "blob");
    s.hello(version);
    const ServerMessage w = s.readMessage();
    ASSERT_TRUE(std::holds_alternative<Welcome>(w)) << messageType(w);
    EXPECT_EQ(std::get<Welcome>(w).protocol, version);
    s.sendText(serialize(ClientMessage{st}));
    const ServerMessage m = s.readMessage();
    ASSERT_TRUE(std::holds_alternative<ErrorMessage>(m)) << messageType(m);
    EXPECT_NE(std::get<ErrorMessage>(m).message.find(needs), std::string::npos)
        << std::get<ErrorMessage>(m).message;
}

// The cloud `params` asks for, which need protocol `version`: refused one
// version below it, described on `s` (a connection of the current version).
CloudHeader describedOnlyFromVersion(uint16_t port, RawStream& s, const CloudParams& params,
                                     int version) {
    Stream st;
    st.cloud.params = params;
    st.stop = SampleCountStop{1};
    expectRefusedBelowItsVersion(port, st, version - 1,
                                 "protocol version " + std::to_string(version));
    const ServerMessage m = answerTo(s, st);
    if (!std::holds_alternative<CloudDescription>(m)) {
        ADD_FAILURE() << "no cloud description: " << messageType(m);
        return {};
    }
    return std::get<CloudDescription>(m).header;
}

TEST_F(StreamTest, VersionTwoCloudFieldsNeedAVersionTwoConnection) {
    startServer();
    CloudParams params{"blob", kCloudSamples};
    params.normals = true;
    params.image = ImageTarget{256, 256, 1.0};
    RawStream s(port, "blob");
    const CloudHeader h = describedOnlyFromVersion(port, s, params, 2);
    EXPECT_EQ(h.attributes, std::vector<std::string>{"normal_oct16"});
    EXPECT_EQ(h.chunkCoding, ChunkCoding::Set);
    EXPECT_EQ(h.precision, precisionForImages(h.volume, ImageTarget{256, 256, 1.0}));
    ASSERT_FALSE(HasFailure());
    // The frames still say version 1, which every peer reads.
    bool binary = false;
    const std::string frame = s.readRaw(&binary);
    ASSERT_TRUE(binary);
    EXPECT_EQ(uint8_t(frame[4]) | (uint8_t(frame[5]) << 8), kFrameVersion);
}

TEST_F(StreamTest, ADensityMappingNeedsAVersionThreeConnection) {
    startServer();
    CloudParams params{"blob", kCloudSamples};
    params.density = parseWindow("5,40", "window");
    RawStream s(port, "blob");
    const CloudHeader h = describedOnlyFromVersion(port, s, params, 3);
    EXPECT_EQ(h.formatVersion, 3);
    EXPECT_EQ(h.volume.density.transfer, DensityTransfer::Window);
    EXPECT_EQ(h.volume.density.low, 5.0);
    EXPECT_EQ(h.volume.density.high, 40.0);
}

TEST_F(StreamTest, AnImageTooFineForAnyCloudIsALimitNotAnInternalError) {
    startServer();
    Stream st;
    st.cloud.params = CloudParams{"blob", kCloudSamples};
    st.cloud.params->image = ImageTarget{16384, 16384, 1.0};
    st.stop = SampleCountStop{1};
    RawStream s(port, "blob");
    const ServerMessage m = answerTo(s, st);
    ASSERT_TRUE(std::holds_alternative<ErrorMessage>(m)) << messageType(m);
    const ErrorMessage& e = std::get<ErrorMessage>(m);
    EXPECT_EQ(e.code, ErrorCode::LimitExceeded) << e.message;
    EXPECT_NE(e.message.find("image 16384x16384"), std::string::npos) << e.message;
    EXPECT_NE(e.message.find("a smaller image"), std::string::npos) << e.message;
    ProgressiveView view(settings("after"));
    EXPECT_EQ(run(request(SampleCountStop{kChunk}), view).samples, endFor(kChunk));
}

TEST_F(StreamTest, PauseHoldsFramesAndStopEndsTheStream) {
    startServer();
    RawStream s(port, "blob");
    s.greet();
    requestCloud(s);
    s.sendText(serialize(ClientMessage{Pause{}}));
    ServerMessage m = afterProgress(s);
    ASSERT_TRUE(std::holds_alternative<CloudDescription>(m)) << messageType(m);
    EXPECT_EQ(std::get<CloudDescription>(m).endSample, kCloudSamples);
    // Paused before the cloud was ready: no frame comes, so "stop" is
    // answered at once, at the first sample.
    s.sendText(serialize(ClientMessage{protocol::Stop{}}));
    m = s.readMessage();
    ASSERT_TRUE(std::holds_alternative<Done>(m)) << messageType(m);
    EXPECT_EQ(std::get<Done>(m).reason, DoneReason::Stopped);
    EXPECT_EQ(std::get<Done>(m).samples, 0u);
}

TEST_F(StreamTest, SetStopMidStreamMovesTheEnd) {
    startServer();
    RawStream s(port, "blob");
    s.greet();
    requestCloud(s);
    uint64_t frames = 0, samples = 0;
    for (;;) {
        bool binary = false;
        const std::string m = s.readRaw(&binary);
        if (binary) {
            const auto bytes = std::span(reinterpret_cast<const uint8_t*>(m.data()), m.size());
            const FrameView f = decodeFrame(bytes);
            EXPECT_EQ(f.header.firstSample, samples);
            samples += f.header.sampleCount;
            // After the first frame, the rule changes to three chunks.
            if (frames++ == 0)
                s.sendText(serialize(ClientMessage{SetStop{SampleCountStop{3 * kChunk}}}));
            s.sendText(serialize(ClientMessage{Ack{f.header.sequence, samples, 0}}));
            continue;
        }
        const ServerMessage msg = parseServerMessage(m);
        if (const auto* c = std::get_if<CloudDescription>(&msg)) {
            EXPECT_EQ(c->endSample, kCloudSamples);
        }
        if (const auto* d = std::get_if<Done>(&msg)) {
            EXPECT_EQ(d->reason, DoneReason::StopRuleMet);
            EXPECT_EQ(d->samples, endFor(3 * kChunk));
            break;
        }
        ASSERT_FALSE(std::holds_alternative<ErrorMessage>(msg)) << m;
    }
    EXPECT_EQ(samples, endFor(3 * kChunk));
    // A stop that crosses the done is no error; the connection still works.
    s.sendText(serialize(ClientMessage{protocol::Stop{}}));
    s.sendText(serialize(ClientMessage{Pause{}}));
    const ServerMessage m = s.readMessage();
    ASSERT_TRUE(std::holds_alternative<ErrorMessage>(m)) << messageType(m);
    EXPECT_EQ(std::get<ErrorMessage>(m).code, ErrorCode::BadRequest);  // the pause, not the stop
}

TEST_F(StreamTest, ShutdownTellsAStreamingClientAndCloses) {
    startServer();
    RawStream s(port, "blob");
    s.greet();
    requestCloud(s);
    s.sendText(serialize(ClientMessage{Pause{}}));
    ASSERT_TRUE(std::holds_alternative<CloudDescription>(afterProgress(s)));
    // A future's destructor waits for it, even when an assertion returns early.
    auto stopper = std::async(std::launch::async, [this] { server->stop(); });
    const ServerMessage m = s.readMessage();
    ASSERT_TRUE(std::holds_alternative<ErrorMessage>(m)) << messageType(m);
    EXPECT_EQ(std::get<ErrorMessage>(m).code, ErrorCode::ShuttingDown);
    EXPECT_TRUE(s.closedByServer());
    stopper.get();
}

TEST_F(StreamTest, NoHelloWithinTheIdleTimeoutIsClosed) {
    server::HttpServerLimits limits = testLimits();
    limits.streamIdleTimeout = std::chrono::milliseconds(300);
    startServer(limits);
    RawStream s(port, "blob");
    const ServerMessage m = s.readMessage();
    ASSERT_TRUE(std::holds_alternative<ErrorMessage>(m)) << messageType(m);
    EXPECT_EQ(std::get<ErrorMessage>(m).code, ErrorCode::Timeout);
    EXPECT_TRUE(s.closedByServer());
    // The server counts the close after it has closed: allow it a moment.
    const char* closed = "mcvr_http_connections_closed_total{reason=\"timeout\"}";
    for (int i = 0; i < 100 && metric(closed) < 1; ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    EXPECT_GE(metric(closed), 1);
}

}  // namespace
}  // namespace mcvr::test
