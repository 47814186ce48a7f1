// The stream's Beast adapter (BasicStreamSession) over Beast's in-memory
// test stream: whole exchanges, reads and writes cut into pieces, a reset, a
// server stop, an oversized message, and a failure injected at every step of
// the server's side (test::fail_count). Client and server are coroutines on
// one io_context, so every run is the same.

#include <boost/asio/co_spawn.hpp>
#include <boost/asio/detached.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/use_awaitable.hpp>
#include <boost/beast/_experimental/test/stream.hpp>
#include <boost/beast/http/read.hpp>

#include <gtest/gtest.h>

#include "server/stream/stream_session.h"
#include "tests/server/stream_machine_driver.h"

namespace mcvr::test {
namespace {

namespace net = boost::asio;
namespace beast = boost::beast;
namespace websocket = beast::websocket;
using namespace protocol;
using namespace std::chrono_literals;
using TestStream = beast::test::stream;
using Session = server::BasicStreamSession<TestStream>;
using ClientSocket = websocket::stream<TestStream>;

constexpr uint64_t kBudget = 20000;  // samples: a few frames of the test cloud

/// What the client saw of one exchange.
struct ClientLog {
    std::vector<ServerMessage> texts;
    std::vector<FrameHeader> frames;
    bool payloadsMatch = true;  ///< every frame carried the file's chunks
    bool done = false;          ///< `done` came
    bool closedCleanly = false;
    std::string failure;  ///< what ended the exchange otherwise
    websocket::close_reason closeReason;
};

/// What the client does besides streaming to the end.
enum class Twist { None, ResetAfterAFrame, StopServerAfterAFrame, OversizedMessage };

// The messages are made before each co_await: GCC 12 mishandles
// temporaries that live across one.
net::awaitable<void> sendText(ClientSocket& ws, std::string text) {
    ws.text(true);
    co_await ws.async_write(net::buffer(text), net::use_awaitable);
}

/// Checks and acknowledges one frame.
net::awaitable<void> takeFrame(ClientSocket& ws, const std::string& bytes, ClientLog& log) {
    const auto span = std::span(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
    const FrameView f = decodeFrame(span);
    log.frames.push_back(f.header);
    const auto expected = testCloudChunks(f.header.firstChunk, f.header.chunkCount);
    log.payloadsMatch = log.payloadsMatch && std::equal(f.payload.begin(), f.payload.end(),
                                                        expected.begin(), expected.end());
    std::string ack = serialize(ClientMessage{Ack{f.header.sequence, 0, 0}});
    co_await sendText(ws, std::move(ack));
}

class StreamSessionTest : public ::testing::Test {
  protected:
    StreamSessionTest() : serverLog([this](const std::string& line) { logLines.push_back(line); }) {
        limits.streamIdleTimeout = 2s;
    }

    std::unique_ptr<server::StreamMachine> machine() {
        auto clouds = std::make_unique<FakeClouds>();
        clouds->offerTestCloud();
        return std::make_unique<server::StreamMachine>(
            server::StreamMachine::Shared{limits, 2s, uint64_t(1) << 24, metrics, connections,
                                          serverLog},
            std::move(clouds), "lumpy", "test-peer", server::StreamMachine::Clock::now());
    }

    /// Reads the upgrade request as the HTTP session would, then hands the
    /// connection to a stream session.
    net::awaitable<void> serve(TestStream next) {
        beast::flat_buffer buffer;
        server::Request request;
        try {
            co_await beast::http::async_read(next, buffer, request, net::use_awaitable);
        } catch (const boost::system::system_error&) {
            next.close();
            server_ = Server::GaveUp;
            co_return;
        }
        server_ = Server::Upgraded;
        session = std::make_shared<Session>(std::move(next), machine());
        session->start(std::move(request));
    }

    net::awaitable<void> client(ClientSocket& ws, ClientLog& out, Twist twist) {
        try {
            co_await ws.async_handshake("127.0.0.1", "/api/v1/volumes/lumpy/stream",
                                        net::use_awaitable);
            std::string hello = serialize(ClientMessage{Hello{kProtocolVersion, "session-test/1"}});
            co_await sendText(ws, std::move(hello));
            if (twist == Twist::OversizedMessage) {
                const std::string big(2u << 20, 'x');
                co_await ws.async_write(net::buffer(big), net::use_awaitable);
                co_await readToTheEnd(ws, out, twist);
                co_return;
            }
            std::string request =
                serialize(ClientMessage{testCloudRequest(0, SampleCountStop{kBudget})});
            co_await sendText(ws, std::move(request));
            co_await readToTheEnd(ws, out, twist);
            if (twist == Twist::ResetAfterAFrame) co_return;
            out.done = true;
            co_await ws.async_close(websocket::close_code::normal, net::use_awaitable);
            out.closedCleanly = true;
        } catch (const boost::system::system_error& e) {
            out.failure = e.code().message();
            out.closeReason = ws.reason();
        }
    }

    net::awaitable<void> readToTheEnd(ClientSocket& ws, ClientLog& out, Twist twist) {
        beast::flat_buffer buffer;
        for (;;) {
            co_await ws.async_read(buffer, net::use_awaitable);
            const std::string bytes = beast::buffers_to_string(buffer.data());
            buffer.consume(buffer.size());
            if (ws.got_text()) {
                out.texts.push_back(parseServerMessage(bytes));
                if (std::holds_alternative<Done>(out.texts.back())) co_return;
                continue;
            }
            co_await takeFrame(ws, bytes, out);
            if (out.frames.size() > 1) continue;
            if (twist == Twist::ResetAfterAFrame) {
                beast::get_lowest_layer(ws).close();
                co_return;
            }
            if (twist == Twist::StopServerAfterAFrame) session->stop();
        }
    }

    /// One exchange: the server's side fails from its `failAt`-th operation
    /// on. It ends when the client has finished and the server has closed
    /// (or, failing before the upgrade, given up): what Beast still holds
    /// then (its idle timer) goes with the io_context.
    ClientLog run(Twist twist = Twist::None, size_t failAt = size_t(-1), size_t pieces = 0) {
        net::io_context ioc;
        beast::test::fail_count failures(failAt);
        TestStream serverSide(ioc, failures), clientSide(ioc);
        if (pieces > 0) {
            serverSide.read_size(pieces);
            clientSide.read_size(pieces);
            clientSide.write_size(pieces);
        }
        clientSide.connect(serverSide);
        ClientSocket ws(std::move(clientSide));
        ClientLog out;
        bool clientDone = false;
        const double closedBefore = closedInAll();
        net::co_spawn(ioc, serve(std::move(serverSide)), net::detached);
        net::co_spawn(ioc, client(ws, out, twist), [&](std::exception_ptr) { clientDone = true; });
        server_ = Server::Reading;
        const auto serverDone = [&] {
            return server_ == Server::GaveUp ||
                   (server_ == Server::Upgraded && closedInAll() > closedBefore);
        };
        while (!(clientDone && serverDone()) && ioc.run_one_for(5s) > 0) {
        }
        EXPECT_TRUE(clientDone && serverDone()) << "the exchange did not end";
        session.reset();
        return out;
    }

    /// Every count a session holds is back where it started.
    void expectReleased() {
        EXPECT_EQ(metrics.sessionsOpen, 0);
        EXPECT_EQ(connections.connectionsOpen, 0);
        EXPECT_EQ(metrics.queuedBytes, 0);
    }

    double closedFor(const std::string& reason) {
        std::string text;
        connections.text(text);
        const std::string key = "reason=\"" + reason + "\"} ";
        const size_t at = text.find(key);
        return at == std::string::npos ? 0.0 : std::stod(text.substr(at + key.size()));
    }

    /// Connections closed for any reason.
    double closedInAll() {
        std::string text;
        connections.text(text);
        double n = 0;
        const std::string key = "\nmcvr_http_connections_closed_total{";
        for (size_t at = text.find(key); at != std::string::npos; at = text.find(key, at + 1))
            n += std::stod(text.substr(text.find("} ", at) + 2));
        return n;
    }

    server::StreamLimits limits;
    server::StreamMetrics metrics;
    server::HttpMetrics connections;
    std::vector<std::string> logLines;
    server::ServerLog serverLog;
    std::shared_ptr<Session> session;

  private:
    /// Where the server's side of the run stands.
    enum class Server { Reading, GaveUp, Upgraded } server_ = Server::Reading;
};

uint64_t budgetEnd() {
    const CloudHeader& h = testCloud().header;
    return firstSampleOfChunk(h, chunkOfSample(h, kBudget - 1) + 1);
}

void expectWholeExchange(const ClientLog& log) {
    EXPECT_TRUE(log.done) << log.failure;
    EXPECT_TRUE(log.closedCleanly) << log.failure;
    ASSERT_GE(log.texts.size(), 3u);
    EXPECT_TRUE(std::holds_alternative<Welcome>(log.texts.front()));
    EXPECT_TRUE(std::holds_alternative<CloudDescription>(log.texts[1]));
    const auto* done = std::get_if<Done>(&log.texts.back());
    ASSERT_NE(done, nullptr);
    EXPECT_EQ(done->reason, DoneReason::StopRuleMet);
    EXPECT_EQ(done->samples, budgetEnd());
    EXPECT_TRUE(log.payloadsMatch);
    uint64_t samples = 0;
    for (const auto& f : log.frames) {
        EXPECT_EQ(f.firstSample, samples);
        samples += f.sampleCount;
    }
    EXPECT_EQ(samples, budgetEnd());
}

TEST_F(StreamSessionTest, AWholeExchangeOverAnInMemoryStream) {
    const ClientLog seen = run();
    expectWholeExchange(seen);
    EXPECT_GE(seen.frames.size(), 3u);
    EXPECT_EQ(closedFor("done"), 1);
    EXPECT_EQ(metrics.frames, seen.frames.size());
    expectReleased();
}

TEST_F(StreamSessionTest, ReadsAndWritesCutIntoPiecesStillCarryWholeMessages) {
    for (const size_t piece : {1, 7, 100}) {
        SCOPED_TRACE(piece);
        const ClientLog seen = run(Twist::None, size_t(-1), piece);
        expectWholeExchange(seen);
    }
    expectReleased();
}

TEST_F(StreamSessionTest, AClientResetMidStreamIsTheClientsClose) {
    const ClientLog seen = run(Twist::ResetAfterAFrame);
    EXPECT_FALSE(seen.done);
    EXPECT_EQ(closedFor("client"), 1);
    expectReleased();
}

TEST_F(StreamSessionTest, AServerStopMidStreamSaysShuttingDownAndCloses) {
    const ClientLog seen = run(Twist::StopServerAfterAFrame);
    EXPECT_FALSE(seen.done);
    ASSERT_FALSE(seen.texts.empty());
    const auto* e = std::get_if<ErrorMessage>(&seen.texts.back());
    ASSERT_NE(e, nullptr) << messageType(seen.texts.back());
    EXPECT_EQ(e->code, ErrorCode::ShuttingDown);
    EXPECT_EQ(seen.closeReason.code, websocket::close_code::normal) << seen.failure;
    EXPECT_EQ(closedFor("shutdown"), 1);
    expectReleased();
}

TEST_F(StreamSessionTest, AMessageOverTheReadLimitIsClosedAsTooBig) {
    const ClientLog seen = run(Twist::OversizedMessage);
    EXPECT_FALSE(seen.done);
    EXPECT_EQ(seen.closeReason.code, websocket::close_code::too_big) << seen.failure;
    EXPECT_EQ(closedFor("limit"), 1);
    EXPECT_TRUE(std::any_of(logLines.begin(), logLines.end(), [](const std::string& l) {
        return l.find("a message over 1048576 bytes") != std::string::npos;
    }));
    expectReleased();
}

// Beast's way with sessions: fail the n-th operation for every n until a
// run gets through. Each failed run must end the connection on both sides,
// close it for a reason, and give back every count it held.
TEST_F(StreamSessionTest, AFailureAtEveryStepEndsTheConnectionCleanly) {
    size_t failedRuns = 0;
    for (size_t failAt = 0; failAt < 500; ++failAt) {
        SCOPED_TRACE(failAt);
        const ClientLog seen = run(Twist::None, failAt);
        expectReleased();
        if (seen.done && seen.closedCleanly) {
            expectWholeExchange(seen);
            break;
        }
        ++failedRuns;
        EXPECT_FALSE(seen.failure.empty()) << "the client was not told the connection ended";
        EXPECT_TRUE(seen.payloadsMatch);
    }
    EXPECT_GT(failedRuns, 10u) << "too few steps to fail";
    std::string text;
    connections.text(text);
    EXPECT_NE(text.find("reason=\"error\""), std::string::npos) << text;
}

}  // namespace
}  // namespace mcvr::test
