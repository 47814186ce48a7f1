// GET /api/v1/volumes/{name}/render/stream against a real server on
// loopback: the response parses as multipart/x-mixed-replace, the frames
// refine (X-Samples strictly grows to the budget), the last frame equals the
// offline render of that prefix bit for bit, the network threads stay free
// while a stream renders, and a client that goes away frees its worker;
// and both streams over HTTPS and WSS.

#include <functional>
#include <optional>
#include <regex>

#include <boost/beast/core/buffers_to_string.hpp>
#include <boost/beast/websocket.hpp>

#include "core/cloud/cloud_reader.h"
#include "core/image/image_io.h"
#include "core/render/coarse_projection.h"
#include "core/render/residual_film.h"
#include "tests/server/render_fixture.h"

namespace mcvr::test {
namespace {

using namespace std::chrono_literals;

struct Part {
    std::map<std::string, std::string> headers;  ///< lower-case names
    std::string body;
};

struct Multipart {
    std::string statusLine;
    std::map<std::string, std::string> headers;
    std::vector<Part> parts;
    bool closed = false;  ///< the closing delimiter came
};

std::map<std::string, std::string> headerFields(const std::string& block) {
    std::map<std::string, std::string> fields;
    size_t at = 0;
    while (at < block.size()) {
        size_t end = block.find("\r\n", at);
        if (end == std::string::npos) end = block.size();
        const std::string line = block.substr(at, end - at);
        const size_t colon = line.find(':');
        if (colon != std::string::npos)
            fields[lower(line.substr(0, colon))] =
                line.substr(line.find_first_not_of(' ', colon + 1));
        at = end + 2;
    }
    return fields;
}

/// Parses a whole multipart/x-mixed-replace response as the server writes
/// it: each part's body is Content-Length bytes followed by the delimiter.
/// Fails the test at the first byte that does not fit.
Multipart parseMultipart(const std::string& bytes, const std::string& boundary) {
    Multipart m;
    const size_t headEnd = bytes.find("\r\n\r\n");
    if (headEnd == std::string::npos) {
        ADD_FAILURE() << "no response header in " << bytes.size() << " bytes";
        return m;
    }
    m.statusLine = bytes.substr(0, bytes.find("\r\n"));
    m.headers = headerFields(bytes.substr(bytes.find("\r\n") + 2, headEnd - bytes.find("\r\n")));
    const std::string open = "--" + boundary + "\r\n";
    size_t at = headEnd + 4;
    if (bytes.compare(at, open.size(), open) != 0) {
        ADD_FAILURE() << "the body does not start with the delimiter";
        return m;
    }
    at += open.size();
    while (at < bytes.size()) {
        const size_t fieldsEnd = bytes.find("\r\n\r\n", at);
        if (fieldsEnd == std::string::npos) break;
        Part p;
        p.headers = headerFields(bytes.substr(at, fieldsEnd - at + 2));
        const size_t length = std::stoul(p.headers["content-length"]);
        p.body = bytes.substr(fieldsEnd + 4, length);
        if (p.body.size() != length) break;  // cut short
        at = fieldsEnd + 4 + length;
        m.parts.push_back(std::move(p));
        const std::string next = "\r\n--" + boundary;
        if (bytes.compare(at, next.size(), next) != 0) {
            ADD_FAILURE() << "part " << m.parts.size() << " is not followed by the delimiter";
            return m;
        }
        at += next.size();
        if (bytes.compare(at, 4, "--\r\n") == 0) {
            m.closed = true;
            at += 4;
            EXPECT_EQ(at, bytes.size()) << "bytes after the closing delimiter";
            break;
        }
        EXPECT_EQ(bytes.compare(at, 2, "\r\n"), 0);
        at += 2;
    }
    return m;
}

class Progressive : public RenderFixture {
  protected:
    std::string request(const std::string& query, const std::string& volume = "blob") {
        return "GET /api/v1/volumes/" + volume + "/render/stream?" + query +
               " HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
    }
    Multipart stream(const std::string& query) {
        RawConnection c(port);
        c.send(request(query));
        bool closed = false;
        const std::string bytes = c.readUntilClosed(std::chrono::seconds(30), &closed);
        EXPECT_TRUE(closed) << "the stream did not end";
        return parseMultipart(bytes, "mcvr-frame");
    }
};

TEST_F(Progressive, FramesRefineAndTheLastEqualsTheOfflineRenderOfItsPrefix) {
    renderLimits.frameInterval = std::chrono::milliseconds(1);
    startServer();
    ASSERT_EQ(render("width=8&height=8&samples=1000").status, 200);  // the cloud is ready
    const auto cloud = cloudFile(false);
    for (const std::string format : {"png", "exr"}) {
        SCOPED_TRACE(format);
        const Multipart m =
            stream("width=64&height=48&azimuth=30&elevation=10&samples=1000000&format=" + format);
        EXPECT_EQ(m.statusLine, "HTTP/1.1 200 OK");
        EXPECT_EQ(m.headers.at("content-type"), "multipart/x-mixed-replace; boundary=mcvr-frame");
        EXPECT_EQ(m.headers.at("cache-control"), "no-store");
        ASSERT_TRUE(m.closed);
        // At least the first 64K-sample frame and the last; how many lie
        // between depends on how fast the worker adds samples while a part
        // is written, which a loaded machine changes.
        ASSERT_GE(m.parts.size(), 2u) << "a 1M-sample budget in 64K blocks at 1 ms a frame";
        uint64_t previous = 0;
        for (const Part& p : m.parts) {
            EXPECT_EQ(p.headers.at("content-type"), format == "png" ? "image/png" : "image/x-exr");
            const uint64_t samples = std::stoull(p.headers.at("x-samples"));
            EXPECT_GT(samples, previous);
            previous = samples;
            EXPECT_GT(std::stod(p.headers.at("x-estimated-rmse")), 0.0);
        }
        EXPECT_EQ(previous, 1000000u);
        EXPECT_EQ(m.parts.front().headers.at("x-samples"), "65536");

        const auto served = scratch.path() / ("served." + format);
        const auto offlineFile = scratch.path() / ("offline." + format);
        writeFile(served, m.parts.back().body);
        const std::string out = offline(
            cloud.string() + " --size 64x48 --azimuth 30 --elevation 10 --samples 1000000 " +
            (format == "png" ? "-o " : "-o " + scratch.path().string() + "/o8.png --float ") +
            offlineFile.string());
        if (format == "png") {
            const auto got = readImage8(served.string()), want = readImage8(offlineFile.string());
            EXPECT_EQ(got.data, want.data);
            EXPECT_GT(*std::max_element(want.data.begin(), want.data.end()), 0);
            // An earlier frame is a coarser image: not equal to the last.
            writeFile(served, m.parts.front().body);
            EXPECT_NE(readImage8(served.string()).data, want.data);
        } else {
            EXPECT_EQ(readImageFloat(served.string()).data,
                      readImageFloat(offlineFile.string()).data);  // bit for bit
        }
    }
}

// A residual image's first frame is its coarse projection, of no samples
// and no error estimate yet; the signed samples refine it up to the
// residual's budget for one gray level (at least into the first chunk of
// each sign), and the last frame is the offline render of the same cloud.
TEST_F(Progressive, AResidualStreamStartsWithTheCoarseImageAndEndsAtTheResidualBudget) {
    renderLimits.frameInterval = std::chrono::milliseconds(1);
    startServer();
    ASSERT_EQ(render("width=8&height=8&samples=1000&residual=2").status, 200);
    const auto cloud = residualCloudFile("2");
    const Multipart m = stream("width=40&height=32&azimuth=30&elevation=10&residual=2&format=exr");
    ASSERT_TRUE(m.closed);
    ASSERT_GE(m.parts.size(), 2u);
    EXPECT_EQ(m.parts.front().headers.at("x-samples"), "0");
    EXPECT_EQ(m.parts.front().headers.at("x-estimated-rmse"), "inf");
    uint64_t previous = 0;
    for (size_t i = 1; i < m.parts.size(); ++i) {
        const uint64_t samples = std::stoull(m.parts[i].headers.at("x-samples"));
        EXPECT_GT(samples, previous);
        previous = samples;
    }
    const auto frame = [&](const Part& p) {
        writeFile(scratch.path() / "frame.exr", p.body);
        return readImageFloat((scratch.path() / "frame.exr").string()).data;
    };
    const std::string out = offline(
        cloud.string() + " --size 40x32 --azimuth 30 --elevation 10 --samples " +
        m.parts.back().headers.at("x-samples") + " -o " + (scratch.path() / "o.png").string() +
        " --float " + (scratch.path() / "o.exr").string());
    EXPECT_EQ(frame(m.parts.back()), readImageFloat((scratch.path() / "o.exr").string()).data);
    std::smatch asks;
    ASSERT_TRUE(std::regex_search(out, asks, std::regex("asks ([0-9]+)\\)"))) << out;
    // The second 64K chunk holds the first negative samples.
    EXPECT_EQ(previous, std::max<uint64_t>(std::stoull(asks[1].str()), 65536 + 1));

    const CloudReader reader(cloud);
    ViewParams view;
    view.azimuthDeg = 30;
    view.elevationDeg = 10;
    const Camera camera(reader.header().volume, view, {40, 32});
    FilmSettings film;
    film.size = {40, 32};
    const ResidualFilm coarse(reader.header(), film,
                              coarseProjection(*reader.coarse(), reader.header(), camera));
    EXPECT_EQ(frame(m.parts.front()), coarse.intensity());
}

TEST_F(Progressive, HeadAndErrorsAreOrdinaryResponses) {
    startServer();
    ASSERT_EQ(render("width=8&height=8&samples=1000").status, 200);
    const HttpReply head =
        httpRequest(port, "/api/v1/volumes/blob/render/stream?width=16", {}, bhttp::verb::head);
    EXPECT_EQ(head.status, 200);
    EXPECT_EQ(head.header("content-type"), "multipart/x-mixed-replace; boundary=mcvr-frame");
    const HttpReply bad = get("/api/v1/volumes/blob/render/stream?width=100000");
    EXPECT_EQ(bad.status, 400);
    EXPECT_NE(bad.body.find("'width'"), std::string::npos) << bad.body;
    EXPECT_EQ(get("/api/v1/volumes/nothing/render/stream").status, 404);
}

TEST_F(Progressive, BearerTokensGuardBothStreams) {
    useTokens(R"({"volumes": {"blob": ["s3cret"]}})");
    startServer();
    const std::string stream = "/api/v1/volumes/blob/render/stream?width=16&height=16";
    EXPECT_EQ(get(stream).status, 401);
    EXPECT_EQ(get(stream, {{"Authorization", "Bearer wrong"}}).status, 404);
    EXPECT_EQ(get("/api/v1/volumes/blob/render/ws", {{"Authorization", "Bearer wrong"}}).status,
              404);
    // The right token reaches the stream (here its header, by HEAD).
    const HeaderList right = {{"Authorization", "Bearer s3cret"}};
    ASSERT_EQ(render("width=8&height=8&samples=1000", right).status, 200);  // the cloud is ready
    const HttpReply head = httpRequest(port, stream, right, bhttp::verb::head);
    EXPECT_EQ(head.status, 200);
    EXPECT_EQ(head.header("content-type"), "multipart/x-mixed-replace; boundary=mcvr-frame");
}

TEST_F(Progressive, ADroppedClientFreesItsWorkerAndNetworkThreadsStayFree) {
    // One render slot, a short deadline to wait for it, and a write timeout
    // far longer than the test: only the client's going away can free the
    // slot of a stream whose client stopped reading.
    renderLimits.concurrency = 1;
    renderLimits.deadline = std::chrono::milliseconds(1500);
    renderLimits.frameInterval = std::chrono::milliseconds(1);
    // 64 frames of 64K samples: more bytes than the socket buffers hold.
    renderLimits.cloudSamples = uint64_t(4) << 20;
    server::HttpServerLimits limits = testLimits();
    limits.writeTimeout = std::chrono::seconds(60);
    startServer(limits);
    ASSERT_EQ(render("width=8&height=8&samples=1000").status, 200);

    // Large PNG frames of a noisy image to a client with a small window
    // that reads nothing: the server's writes stall with the socket full.
    auto held = std::make_unique<RawConnection>(port, 4096);
    held->send(request("width=2048&height=2048&samples=4M"));
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));

    auto t0 = std::chrono::steady_clock::now();
    EXPECT_EQ(get("/healthz").status, 200);
    EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::milliseconds(1000));
    // The stream holds the only slot: a render waits out its deadline.
    const HttpReply waited = get("/api/v1/volumes/blob/render?width=8&height=8&samples=2000");
    EXPECT_EQ(waited.status, 503) << waited.body;
    EXPECT_NE(waited.body.find("deadline_exceeded"), std::string::npos) << waited.body;

    held.reset();  // the client goes away with bytes unread
    t0 = std::chrono::steady_clock::now();
    const HttpReply freed = get("/api/v1/volumes/blob/render?width=8&height=8&samples=3000");
    // Held, the slot would outlast the 1.5 s deadline (a 503, as above).
    EXPECT_EQ(freed.status, 200) << freed.body;
    EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::milliseconds(1500));
    EXPECT_TRUE(logHas("\"event\":\"progressive_done\"")) << "no progressive_done line";
    EXPECT_TRUE(logHas("\"reason\":\"client\""));
}

/// A blocking WebSocket client of /render/ws.
class RenderSocket {
  public:
    /// `receiveBufferBytes` > 0 shrinks the socket's receive buffer, so that
    /// a client that stops reading stalls the server's write at once.
    RenderSocket(uint16_t port, const std::string& volume, int receiveBufferBytes = 0) : ws_(io_) {
        ws_.next_layer().open(net::ip::tcp::v4());
        if (receiveBufferBytes > 0)
            ws_.next_layer().set_option(net::socket_base::receive_buffer_size(receiveBufferBytes));
        ws_.next_layer().connect({net::ip::make_address("127.0.0.1"), port});
        ws_.handshake("127.0.0.1", "/api/v1/volumes/" + volume + "/render/ws");
    }
    void send(const nlohmann::json& view) {
        ws_.text(true);
        ws_.write(net::buffer(view.dump()));
    }
    /// The next frame (its JSON and image) or error (JSON, no image).
    void readOne(boost::beast::flat_buffer& b) { ws_.read(b); }
    std::pair<nlohmann::json, std::string> next() {
        boost::beast::flat_buffer b;
        ws_.read(b);
        EXPECT_TRUE(ws_.got_text());
        const auto j = nlohmann::json::parse(boost::beast::buffers_to_string(b.data()));
        if (j["type"] != "frame") return {j, ""};
        boost::beast::flat_buffer image;
        ws_.read(image);
        EXPECT_TRUE(ws_.got_binary());
        return {j, boost::beast::buffers_to_string(image.data())};
    }

    /// Reads, answering the server's pings, until the server closes the
    /// connection: its close reason, or nullopt if it is still open after
    /// `limit`.
    std::optional<std::string> closeReasonWithin(std::chrono::milliseconds limit) {
        std::optional<std::string> reason;
        boost::beast::flat_buffer b;
        std::function<void(boost::beast::error_code, size_t)> onRead =
            [&](boost::beast::error_code ec, size_t) {
                if (ec == boost::beast::websocket::error::closed)
                    reason = std::string(ws_.reason().reason.c_str());
                else if (ec)
                    reason = "error: " + ec.message();
                else
                    ws_.async_read(b, onRead);
            };
        ws_.async_read(b, onRead);
        io_.restart();
        io_.run_for(limit);
        const bool open = !reason;
        if (open) {
            ws_.next_layer().cancel();
            io_.restart();
            io_.run();
        }
        return open ? std::nullopt : reason;
    }

  private:
    net::io_context io_;
    boost::beast::websocket::stream<net::ip::tcp::socket> ws_;
};

TEST_F(Progressive, AWebSocketWithNoViewRunningIsClosedAfterTheIdleTimeout) {
    server::HttpServerLimits limits = testLimits();
    limits.streamIdleTimeout = 2000ms;
    startServer(limits);
    ASSERT_EQ(render("width=8&height=8&samples=1000").status, 200);
    // The server's clock starts before the client sees its handshake or a
    // frame, by as much as a loaded machine delays them: the bounds below
    // leave it half a second.
    // One that never asks for a view; its reads answer the server's pings.
    RenderSocket idle(port, "blob");
    const auto opened = std::chrono::steady_clock::now();
    const auto reason = idle.closeReasonWithin(10s);
    ASSERT_TRUE(reason) << "an idle render WebSocket stayed open";
    EXPECT_NE(reason->find("idle timeout: no view asked for within 2 s"), std::string::npos)
        << *reason;
    EXPECT_GE(std::chrono::steady_clock::now() - opened, 1500ms);
    EXPECT_TRUE(logHas("\"closed\":\"timeout\""));

    // One whose view ends: the clock starts at its last frame, not at the
    // upgrade (which would close it within 1 s of its last frame).
    RenderSocket viewer(port, "blob");
    std::this_thread::sleep_for(1000ms);
    viewer.send({{"width", 16}, {"height", 16}, {"samples", 4000}});
    for (;;) {
        auto [j, image] = viewer.next();
        ASSERT_EQ(j["type"], "frame") << j.dump();
        if (j["last"].get<bool>()) break;
    }
    const auto lastFrame = std::chrono::steady_clock::now();
    ASSERT_TRUE(viewer.closeReasonWithin(10s));
    EXPECT_GE(std::chrono::steady_clock::now() - lastFrame, 1500ms);
}

TEST_F(Progressive, WebSocketFramesRefineAndANewViewCancelsTheOld) {
    renderLimits.frameInterval = std::chrono::milliseconds(1);
    startServer();
    ASSERT_EQ(render("width=8&height=8&samples=1000").status, 200);
    EXPECT_EQ(get("/api/v1/volumes/blob/render/ws").status, 426);
    RenderSocket ws(port, "blob");

    // A bad view is answered and the connection stays open.
    ws.send({{"width", 100000}});
    auto [bad, none] = ws.next();
    EXPECT_EQ(bad["type"], "error");
    EXPECT_EQ(bad["code"], "bad_parameter");
    EXPECT_EQ(bad["view"], 1);

    // View 2: large frames, so that its 1M samples take many frames.
    ws.send({{"width", 2048}, {"height", 2048}, {"samples", 1000000}});
    auto [first, firstImage] = ws.next();
    ASSERT_EQ(first["type"], "frame") << first.dump();
    EXPECT_EQ(first["view"], 2);
    EXPECT_EQ(first["samples"], 65536);
    EXPECT_EQ(first["bytes"], firstImage.size());
    EXPECT_FALSE(first["last"].get<bool>());

    // View 3 replaces it at once: at most the frames already on their way
    // arrive, never its last; then view 3's frames refine to its budget.
    ws.send({{"width", 64}, {"height", 48}, {"azimuth", 30}, {"samples", "200000"}});
    int oldFrames = 0;
    uint64_t previous = 0;
    nlohmann::json last;
    std::string lastImage;
    for (;;) {
        auto [j, image] = ws.next();
        ASSERT_EQ(j["type"], "frame") << j.dump();
        if (j["view"] == 2) {
            ++oldFrames;
            EXPECT_FALSE(j["last"].get<bool>()) << "the replaced view ran to its end";
            continue;
        }
        EXPECT_EQ(j["view"], 3);
        EXPECT_GT(j["samples"].get<uint64_t>(), previous);
        previous = j["samples"].get<uint64_t>();
        if (j["last"].get<bool>()) {
            last = j;
            lastImage = image;
            break;
        }
    }
    EXPECT_LE(oldFrames, 2) << "frames of the replaced view after the new one";
    EXPECT_EQ(last["samples"], 200000);
    // The last frame is the image /render makes of that prefix (which
    // test_render_route holds equal to the offline render).
    const HttpReply still = render("width=64&height=48&azimuth=30&samples=200000");
    ASSERT_EQ(still.status, 200);
    EXPECT_EQ(lastImage, still.body);
    const double rmse = std::stod(still.header("x-estimated-rmse"));  // six digits
    EXPECT_NEAR(last["estimatedRmse"].get<double>(), rmse, 1e-5 * rmse);
}

TEST_F(Progressive, StoppingWhileAWebSocketFrameIsBeingWrittenIsClean) {
    startServer();
    ASSERT_EQ(render("width=8&height=8&samples=1000").status, 200);
    RenderSocket ws(port, "blob", 4096);
    // Float frames of 2048² are megabytes: the server's write of the first
    // image stalls in the socket, since this client reads only its text.
    ws.send({{"width", 2048}, {"height", 2048}, {"samples", 1000000}, {"format", "exr"}});
    boost::beast::flat_buffer text;
    ws.readOne(text);
    ASSERT_NE(boost::beast::buffers_to_string(text.data()).find("\"frame\""), std::string::npos);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));  // the image write is under way
    // The close must neither free the buffers of the write in flight nor
    // wait for the client: stop() returns, and the close is counted.
    server->stop();
    EXPECT_NE(
        server->metrics().text().find("mcvr_http_connections_closed_total{reason=\"shutdown\"} 1"),
        std::string::npos)
        << server->metrics().text();
}

/// Everything a TLS connection reads until the server closes it (a close
/// without TLS's close_notify reads as stream_truncated: the end, too).
std::string readAllTls(TlsSocket& stream) {
    std::string all;
    char buffer[65536];
    boost::beast::error_code ec;
    while (!ec) all.append(buffer, stream.read_some(net::buffer(buffer), ec));
    return all;
}

TEST_F(Progressive, BothStreamsOverHttpsAndWssEqualTheStillRender) {
    tls = true;
    renderLimits.frameInterval = std::chrono::milliseconds(1);
    startServer();
    const std::string view = "width=64&height=48&azimuth=30&samples=200000";
    const HttpReply still = render(view);
    ASSERT_EQ(still.status, 200);

    net::io_context io;
    ssl::context trust = testClientTls(TestCertificates::shared().ca.string());
    TlsSocket https(io, trust);
    connectTls(https, port);
    net::write(https, net::buffer(request(view)));
    const Multipart m = parseMultipart(readAllTls(https), "mcvr-frame");
    ASSERT_TRUE(m.closed);
    ASSERT_GE(m.parts.size(), 1u);
    EXPECT_EQ(m.parts.back().headers.at("x-samples"), "200000");
    EXPECT_EQ(m.parts.back().body, still.body);

    boost::beast::websocket::stream<TlsSocket> wss(io, trust);
    connectTls(wss.next_layer(), port);
    wss.handshake("127.0.0.1", "/api/v1/volumes/blob/render/ws");
    wss.text(true);
    wss.write(net::buffer(
        nlohmann::json{{"width", 64}, {"height", 48}, {"azimuth", 30}, {"samples", "200000"}}
            .dump()));
    for (;;) {
        boost::beast::flat_buffer text, image;
        wss.read(text);
        const auto j = nlohmann::json::parse(boost::beast::buffers_to_string(text.data()));
        ASSERT_EQ(j["type"], "frame") << j.dump();
        wss.read(image);
        if (!j["last"].get<bool>()) continue;
        EXPECT_EQ(j["samples"], 200000);
        EXPECT_EQ(boost::beast::buffers_to_string(image.data()), still.body);
        break;
    }
    wss.close(boost::beast::websocket::close_code::normal);
}

}  // namespace
}  // namespace mcvr::test
