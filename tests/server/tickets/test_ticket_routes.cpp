// Signed URLs of guarded volumes on a real server on loopback: the cloud
// route's ticketed URLs, what the bare hash and altered tickets get, expiry,
// revocation by editing the tokens file, and open volumes' URLs unchanged.
#include <boost/beast/core/buffers_to_string.hpp>
#include <boost/beast/websocket.hpp>

#include "protocol/chunk_frame.h"
#include "protocol/client_messages.h"
#include "tests/server/server_fixture.h"

namespace mcvr::test {
namespace {

using nlohmann::json;

class Tickets : public ServerFixture {
  protected:
    static HeaderList bearer(const std::string& token) {
        return {{"Authorization", "Bearer " + token}};
    }

    /// The ready status of a volume's small cloud, polled with `headers`.
    json readyCloud(const std::string& volume, const HeaderList& headers = {}) {
        const std::string target = "/api/v1/volumes/" + volume + "/cloud?samples=4K";
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
        while (std::chrono::steady_clock::now() < deadline) {
            const HttpReply r = get(target, headers);
            const json j = json::parse(r.body);
            if (r.status == 200 && j.value("state", "") == "ready") return j;
            if (r.status != 202) {
                ADD_FAILURE() << target << ": " << r.status << " " << r.body;
                return j;
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
        ADD_FAILURE() << target << " not ready in time";
        return {};
    }

    static void expectError(const HttpReply& r, int status, const std::string& code,
                            const std::string& inMessage = "") {
        EXPECT_EQ(r.status, status) << r.body;
        const json j = json::parse(r.body);
        EXPECT_EQ(j["error"]["code"], code) << r.body;
        EXPECT_NE(j["error"]["message"].get<std::string>().find(inMessage), std::string::npos)
            << r.body;
    }

    /// Waits (the tokens file is looked at once a second) until `target`
    /// with `headers` is answered `status`.
    void waitForStatus(const std::string& target, const HeaderList& headers, int status) {
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
        while (get(target, headers).status != status) {
            if (std::chrono::steady_clock::now() > deadline) {
                ADD_FAILURE() << target << " never answered " << status;
                return;
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(50));
        }
    }

    /// The answer to `target` once the server has checked the cloud file
    /// it found for it (503 not_ready until then, after a start).
    HttpReply getChecked(const std::string& target, const HeaderList& headers = {}) {
        HttpReply r = get(target, headers);
        for (int i = 0; i < 500 && r.status == 503; ++i) {
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
            r = get(target, headers);
        }
        return r;
    }

    /// A nonexistent cloud's answer, with `hash` put where its hash is.
    std::string absentBody(const std::string& hash) {
        const std::string nobody(32, '0');
        std::string body = get("/api/v1/clouds/" + nobody).body;
        body.replace(body.find(nobody), nobody.size(), hash);
        return body;
    }
};

std::string hashOfUrl(const std::string& url) {
    const std::string prefix = "/api/v1/clouds/";
    return url.substr(prefix.size(), 32);
}

TEST_F(Tickets, AGuardedCloudOpensToItsSignedUrlOrItsTokenAndIsAbsentToItsBareHash) {
    useTokens(R"({"volumes": {"blob": ["s3cret"]}})");
    startServer();
    const json status = readyCloud("blob", bearer("s3cret"));
    const std::string url = status["url"];
    const std::string hash = hashOfUrl(url);
    ASSERT_EQ(url.find("?ticket="), 47u) << url;
    EXPECT_GT(status["urlExpires"].get<int64_t>(), 0);
    EXPECT_EQ(url.find("s3cret"), std::string::npos) << url;

    const HttpReply signed_ = get(url);
    EXPECT_EQ(signed_.status, 200);
    EXPECT_EQ(signed_.body.size(), status["bytes"].get<size_t>());
    EXPECT_EQ(signed_.header("cache-control").rfind("private, max-age=", 0), 0u)
        << signed_.header("cache-control");
    EXPECT_EQ(get(url, {{"Range", "bytes=0-99"}}).status, 206);
    EXPECT_EQ(get(url, {{"If-None-Match", signed_.header("etag")}}).status, 304);

    // The bare hash tells nothing: the answer of a cloud that does not exist.
    const HttpReply bare = get("/api/v1/clouds/" + hash);
    EXPECT_EQ(bare.status, 404);
    EXPECT_EQ(bare.body, absentBody(hash));
    EXPECT_EQ(get("/api/v1/clouds/" + hash, {{"If-None-Match", signed_.header("etag")}}).status,
              404);
    EXPECT_EQ(get("/api/v1/clouds/" + hash, {{"Range", "bytes=0-99"}}).status, 404);
    EXPECT_EQ(get("/api/v1/clouds/" + hash, bearer("nope")).body, absentBody(hash));
    const HttpReply withToken = get("/api/v1/clouds/" + hash, bearer("s3cret"));
    EXPECT_EQ(withToken.status, 200);
    EXPECT_EQ(withToken.header("cache-control"), "private, max-age=3600");
    EXPECT_EQ(withToken.body, signed_.body);
}

TEST_F(Tickets, AlteredTicketsAndTicketsOfAnotherCloudAreAbsent) {
    useTokens(R"({"volumes": {"blob": ["s3cret"], "cube": ["s3cret"]}})");
    startServer();
    const std::string blob = readyCloud("blob", bearer("s3cret"))["url"];
    const std::string cube = readyCloud("cube", bearer("s3cret"))["url"];
    const std::string blobHash = hashOfUrl(blob), cubeHash = hashOfUrl(cube);
    const std::string ticket = blob.substr(blob.find("?ticket=") + 8);

    // Another cloud's ticket, though the same token opens both.
    EXPECT_EQ(get("/api/v1/clouds/" + cubeHash + "?ticket=" + ticket).body, absentBody(cubeHash));
    std::string tampered = blob;
    tampered.back() = tampered.back() == 'A' ? 'B' : 'A';
    EXPECT_EQ(get(tampered).body, absentBody(blobHash));
    // A later expiry under the old MAC.
    const std::string later = "/api/v1/clouds/" + blobHash + "?ticket=9" + ticket;
    EXPECT_EQ(get(later).body, absentBody(blobHash));
    EXPECT_EQ(get("/api/v1/clouds/" + blobHash + "?ticket=").body, absentBody(blobHash));
    EXPECT_EQ(get("/api/v1/clouds/" + blobHash + "?ticket=1.2.3").body, absentBody(blobHash));
    EXPECT_EQ(get(blob).status, 200);
    EXPECT_EQ(get(cube).status, 200);
}

TEST_F(Tickets, AnExpiredSignedUrlIsRefusedSayingSo) {
    useTokens(R"({"volumes": {"blob": ["s3cret"]}})");
    renderLimits.urlLifetime = std::chrono::seconds(0);  // expired as soon as made
    startServer();
    const std::string url = readyCloud("blob", bearer("s3cret"))["url"];
    const HttpReply r = get(url);
    expectError(r, 403, "ticket_expired", "ask for a new URL");
    EXPECT_NE(r.body.find("expired at 20"), std::string::npos) << r.body;
}

TEST_F(Tickets, RemovingATokenFromTheFileRevokesItsBearerAccessAndItsSignedUrls) {
    useTokens(R"({"volumes": {"blob": ["s3cret", "other"]}})");
    startServer();
    const std::string url = readyCloud("blob", bearer("other"))["url"];
    const std::string kept = readyCloud("blob", bearer("s3cret"))["url"];
    ASSERT_EQ(get(url).status, 200);
    writeFile(renderLimits.tokensFile, R"({"volumes": {"blob": ["s3cret"]}})");
    waitForStatus("/api/v1/volumes/blob", bearer("other"), 404);
    expectError(get(url), 403, "ticket_revoked", "no longer opens it");
    EXPECT_EQ(get(kept).status, 200);
    EXPECT_EQ(get("/api/v1/volumes/blob", bearer("s3cret")).status, 200);
    EXPECT_EQ(get("/api/v1/clouds/" + hashOfUrl(url), bearer("other")).status, 404);
    EXPECT_TRUE(logHas("tokens_reloaded"));

    // A malformed file leaves the tokens as they were, and says so naming it.
    writeFile(renderLimits.tokensFile, R"({"volumes": {"blob": "s3cret"}})");
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (!logHas("tokens_kept") && std::chrono::steady_clock::now() < deadline) {
        get("/api/v1/volumes/blob", bearer("s3cret"));
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    EXPECT_TRUE(logHas(renderLimits.tokensFile.filename().string()));
    EXPECT_EQ(get("/api/v1/volumes/blob", bearer("s3cret")).status, 200);
    EXPECT_EQ(get(kept).status, 200);
    EXPECT_EQ(get(url).status, 403);

    // A volume the file newly guards has its clouds guarded at once.
    const std::string cube = readyCloud("cube")["url"];
    EXPECT_EQ(get(cube).status, 200);
    writeFile(renderLimits.tokensFile, R"({"volumes": {"blob": ["s3cret"], "cube": ["c"]}})");
    waitForStatus(cube, {}, 404);
}

TEST_F(Tickets, OpenVolumesKeepTheirImmutablePublicUrls) {
    useTokens(R"({"volumes": {"blob": ["s3cret"]}})");
    startServer();
    const json status = readyCloud("cube");
    const std::string url = status["url"];
    EXPECT_EQ(url, "/api/v1/clouds/" + status["hash"].get<std::string>());
    EXPECT_FALSE(status.contains("urlExpires"));
    const HttpReply r = get(url);
    EXPECT_EQ(r.status, 200);
    EXPECT_EQ(r.header("cache-control"), "public, max-age=31536000, immutable");
}

TEST_F(Tickets, ReplicasWithOneKeyFileAcceptEachOthersUrlsAndARandomKeyDiesWithItsServer) {
    useTokens(R"({"volumes": {"blob": ["s3cret"]}})");
    startServer();
    const std::string random = readyCloud("blob", bearer("s3cret"))["url"];
    server->stop();
    renderLimits.urlKeyFile = settings.path() / "url.key";
    writeFile(renderLimits.urlKeyFile, "0123456789abcdef0123456789abcdef");
    startServer();
    EXPECT_EQ(getChecked(random).status, 404);
    const std::string keyed = readyCloud("blob", bearer("s3cret"))["url"];
    server->stop();
    startServer();
    EXPECT_EQ(getChecked(keyed).status, 200);
    server->stop();
    writeFile(renderLimits.urlKeyFile, "short");
    try {
        startServer();
        ADD_FAILURE() << "a 5-byte key was taken";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("url.key"), std::string::npos) << e.what();
        server.reset();
    }
}

/// The type and code of the first message after `welcome` that answers a
/// stream of the cloud `hash` over `volume`'s stream ("cloud", or "error"
/// and its code); with `firstOnly`, of the first message of any type
/// ("progress" while the cloud is being checked).
std::string streamByHash(uint16_t port, const std::string& volume, const std::string& hash,
                         const std::string& token, bool firstOnly = false) {
    namespace ws = boost::beast::websocket;
    net::io_context io;
    ws::stream<net::ip::tcp::socket> socket(io);
    socket.next_layer().connect({net::ip::make_address("127.0.0.1"), port});
    socket.set_option(ws::stream_base::decorator([&](ws::request_type& req) {
        if (!token.empty()) req.set(bhttp::field::authorization, "Bearer " + token);
    }));
    socket.handshake("127.0.0.1", "/api/v1/volumes/" + volume + "/stream");
    socket.write(net::buffer(protocol::serialize(protocol::Hello{})));
    protocol::Stream stream;
    stream.cloud.id = protocol::CloudId::fromHex(hash);
    socket.write(net::buffer(protocol::serialize(stream)));
    for (int i = 0; i < 200; ++i) {
        boost::beast::flat_buffer buffer;
        socket.read(buffer);
        if (!socket.got_text()) continue;
        const json m = json::parse(boost::beast::buffers_to_string(buffer.data()));
        const std::string type = m.value("type", "");
        if (type == "cloud") return type;
        if (type == "error") return type + " " + m.value("code", "");
        if (firstOnly && type != "welcome") return type;
    }
    return "no answer";
}

TEST_F(Tickets, AGuardedCloudsHashStreamsOnlyOnItsOwnVolumesStream) {
    useTokens(R"({"volumes": {"blob": ["s3cret"]}})");
    startServer();
    const std::string blob = readyCloud("blob", bearer("s3cret"))["hash"];
    const std::string cube = readyCloud("cube")["hash"];
    EXPECT_EQ(streamByHash(port, "cube", blob, ""), "error not_found");
    EXPECT_EQ(streamByHash(port, "blob", blob, "s3cret"), "cloud");
    // An open volume's cloud is anyone's, on any stream.
    EXPECT_EQ(streamByHash(port, "cube", cube, ""), "cloud");
    EXPECT_EQ(streamByHash(port, "blob", cube, "s3cret"), "cloud");
}

// After a start every cloud file is unchecked until a request asks for it;
// a guarded one's hash still tells a stranger nothing then (not 503 "being
// checked", which would say that the server holds it), while its token
// holders wait for the check and get it.
TEST_F(Tickets, AnUncheckedGuardedCloudIsAbsentToItsBareHashAfterAStart) {
    useTokens(R"({"volumes": {"blob": ["s3cret"]}})");
    startServer();
    const std::string hash = readyCloud("blob", bearer("s3cret"))["hash"];
    readyCloud("cube");
    const std::string target = "/api/v1/clouds/" + hash;
    for (bool stranger : {true, false}) {
        server->stop();
        startServer();
        if (stranger) {
            EXPECT_EQ(get(target).body, absentBody(hash));
            EXPECT_EQ(get(target, bearer("nope")).status, 404);
            EXPECT_EQ(streamByHash(port, "cube", hash, "", true), "error not_found");
        }
        EXPECT_EQ(getChecked(target, bearer("s3cret")).status, 200);
        EXPECT_EQ(get(target).body, absentBody(hash));
    }
}

/// A stream of `volume` opened with `token` that streams the 4K-sample cloud
/// `hash` whole, acknowledging its frames, and then waits for more.
class OpenStream {
  public:
    OpenStream(uint16_t port, const std::string& volume, const std::string& hash,
               const std::string& token)
        : socket_(io_), hash_(hash) {
        namespace ws = boost::beast::websocket;
        socket_.next_layer().connect({net::ip::make_address("127.0.0.1"), port});
        socket_.set_option(ws::stream_base::decorator([&](ws::request_type& req) {
            req.set(bhttp::field::authorization, "Bearer " + token);
        }));
        socket_.handshake("127.0.0.1", "/api/v1/volumes/" + volume + "/stream");
        socket_.write(net::buffer(protocol::serialize(protocol::Hello{})));
        EXPECT_EQ(streamAgain(), "done");
    }

    /// Asks for the whole cloud again; the answer as nextText() gives it.
    std::string streamAgain() {
        protocol::Stream stream;
        stream.cloud.id = protocol::CloudId::fromHex(hash_);
        socket_.text(true);
        socket_.write(net::buffer(protocol::serialize(stream)));
        return nextText();
    }

    /// "done", an error's type and code ("error not_found"), or "closed",
    /// whichever comes first, acknowledging the frames before it.
    std::string nextText() {
        for (;;) {
            boost::beast::flat_buffer buffer;
            boost::beast::error_code ec;
            socket_.read(buffer, ec);
            if (ec) return "closed";
            if (!socket_.got_text()) {
                acknowledge(buffer);
                continue;
            }
            const json m = json::parse(boost::beast::buffers_to_string(buffer.data()));
            const std::string type = m.value("type", "");
            if (type == "error") return type + " " + m.value("code", "");
            if (type == "done") return type;
        }
    }

  private:
    // Frames wait for their acks: the server times out a client that sends none.
    void acknowledge(const boost::beast::flat_buffer& frame) {
        const auto* data = static_cast<const uint8_t*>(frame.data().data());
        const protocol::FrameView f = protocol::decodeFrame({data, frame.size()});
        received_ += f.header.sampleCount;
        bytes_ += frame.size();
        socket_.text(true);
        socket_.write(
            net::buffer(protocol::serialize(protocol::Ack{f.header.sequence, received_, bytes_})));
    }

    net::io_context io_;
    boost::beast::websocket::stream<net::ip::tcp::socket> socket_;
    std::string hash_;
    uint64_t received_ = 0, bytes_ = 0;
};

// A token taken out of the tokens file ends the streams it opened, within
// about a second of the file's next reading (else the stream would idle
// until its 30-second timeout, answered "error timeout"), and no other.
TEST_F(Tickets, RemovingATokenEndsTheStreamsItOpened) {
    useTokens(R"({"volumes": {"blob": ["s3cret", "other"]}})");
    startServer();
    const std::string hash = readyCloud("blob", bearer("s3cret"))["hash"];
    OpenStream revoked(port, "blob", hash, "other"), kept(port, "blob", hash, "s3cret");
    const auto start = std::chrono::steady_clock::now();
    writeFile(renderLimits.tokensFile, R"({"volumes": {"blob": ["s3cret"]}})");
    EXPECT_EQ(revoked.nextText(), "error not_found");
    EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(10));
    EXPECT_EQ(revoked.nextText(), "closed");
    EXPECT_EQ(kept.streamAgain(), "done");
    EXPECT_TRUE(logHas("revoked"));
}

// Image URLs: a ticket from /ticket opens the volume's image routes, for an
// <img src> that cannot send a header.
TEST_F(Tickets, AnImageTicketOpensTheVolumesImageRoutesAndNothingElse) {
    useTokens(R"({"volumes": {"blob": ["s3cret"], "cube": ["c"]}})");
    startServer();
    expectError(get("/api/v1/volumes/blob/ticket"), 401, "unauthorized");
    expectError(get("/api/v1/volumes/blob/ticket", bearer("c")), 404, "not_found");
    const HttpReply issued = get("/api/v1/volumes/blob/ticket", bearer("s3cret"));
    ASSERT_EQ(issued.status, 200) << issued.body;
    EXPECT_EQ(issued.header("cache-control"), "no-store");
    const json j = json::parse(issued.body);
    const std::string ticket = j["ticket"];
    EXPECT_GT(j["expires"].get<int64_t>(), 0);

    const std::string q = "width=8&height=8&samples=1000";
    const HttpReply byTicket = get("/api/v1/volumes/blob/render?" + q + "&ticket=" + ticket);
    ASSERT_EQ(byTicket.status, 200) << byTicket.body;
    EXPECT_EQ(byTicket.header("cache-control"), "private, max-age=3600");
    const HttpReply byToken = get("/api/v1/volumes/blob/render?" + q, bearer("s3cret"));
    EXPECT_EQ(byTicket.body, byToken.body);
    EXPECT_EQ(byTicket.header("etag"), byToken.header("etag"));  // the ticket is no part of it
    EXPECT_EQ(get("/api/v1/volumes/blob/render?" + q + "&ticket=" + ticket,
                  {{"If-None-Match", byToken.header("etag")}})
                  .status,
              304);
    const HttpReply info = get("/iiif/3/blob,30,10/info.json?ticket=" + ticket);
    EXPECT_EQ(info.status, 200) << info.body;
    EXPECT_EQ(info.header("cache-control"), "private, max-age=3600");
    EXPECT_EQ(get("/iiif/3/blob,30,10/full/64,/0/default.png?ticket=" + ticket).status, 200);
    EXPECT_EQ(get("/api/v1/volumes/blob/render/stream?" + q + "&ticket=" + ticket).status, 200);

    // Not the volume's other routes, not another volume, not a forged one:
    // each refused as a request without a token is.
    const HttpReply none = get("/api/v1/volumes/blob/render?" + q);
    for (const std::string& target :
         {"/api/v1/volumes/blob?ticket=" + ticket,
          "/api/v1/volumes/blob/cloud?samples=4K&ticket=" + ticket,
          "/api/v1/volumes/cube/render?" + q + "&ticket=" + ticket,
          "/api/v1/volumes/blob/render?" + q + "&ticket=" + ticket + "x"}) {
        SCOPED_TRACE(target);
        expectError(get(target), 401, "unauthorized");
    }
    EXPECT_EQ(get("/api/v1/volumes/blob/render?" + q + "&ticket=" + ticket + "x").body, none.body);
    // A ticket does not make another.
    expectError(get("/api/v1/volumes/blob/ticket?ticket=" + ticket), 401, "unauthorized");
}

TEST_F(Tickets, ImageTicketsExpireAndAreRevokedWithTheirToken) {
    useTokens(R"({"volumes": {"blob": ["s3cret", "other"]}})");
    renderLimits.urlLifetime = std::chrono::seconds(0);
    startServer();
    const std::string q = "/api/v1/volumes/blob/render?width=8&height=8&samples=1000&ticket=";
    const std::string expired =
        json::parse(get("/api/v1/volumes/blob/ticket", bearer("s3cret")).body)["ticket"];
    expectError(get(q + expired), 403, "ticket_expired", "ask for a new URL");
    server->stop();
    renderLimits.urlLifetime = std::chrono::seconds(3600);
    renderLimits.urlKeyFile = settings.path() / "url.key";
    writeFile(renderLimits.urlKeyFile, std::string(48, 'k'));
    startServer();
    const std::string ticket =
        json::parse(get("/api/v1/volumes/blob/ticket", bearer("other")).body)["ticket"];
    EXPECT_EQ(get(q + ticket).status, 200);
    writeFile(renderLimits.tokensFile, R"({"volumes": {"blob": ["s3cret"]}})");
    waitForStatus(q + ticket, {}, 403);
    expectError(get(q + ticket), 403, "ticket_revoked");
}

TEST_F(Tickets, AnOpenVolumeNeedsNoImageTicket) {
    useTokens(R"({"volumes": {"blob": ["s3cret"]}})");
    startServer();
    const HttpReply r = get("/api/v1/volumes/cube/ticket");
    EXPECT_EQ(r.status, 200) << r.body;
    EXPECT_TRUE(json::parse(r.body)["ticket"].is_null());
    const HttpReply open = get("/api/v1/volumes/cube/render?width=8&height=8&samples=1000");
    EXPECT_EQ(open.header("cache-control"), "public, max-age=3600");
}

}  // namespace
}  // namespace mcvr::test
