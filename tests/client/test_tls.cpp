// TLS end to end: a real server on loopback with a certificate the test
// made (TestCertificates), the real client library over wss://, and the
// refusals: a plain request to the TLS port, a client that does not trust
// the server's CA, an expired certificate, an https:// URL to a plain
// server, and certificate files the server cannot use.

#include <gtest/gtest.h>

#include "client/view_session.h"
#include "core/cloud/cloud_reader.h"
#include "core/render/camera.h"
#include "server/net/tls_context.h"
#include "tests/client/view_session_names.h"
#include "tests/server/server_fixture.h"

namespace mcvr::test {
namespace {

using client::ConnectFailed;

const TestCertificates& certificates() {
    return TestCertificates::shared();
}

class Tls : public ServerFixture {
  protected:
    void SetUp() override {
        ServerFixture::SetUp();
        tls = true;
    }

    ViewSettings settings(const std::string& dir) {
        ViewSettings v;
        v.size = {64, 48};
        v.view.azimuthDeg = 30.0;
        v.view.elevationDeg = 20.0;
        v.outDir = out.path() / dir;
        return v;
    }

    StreamRequest request(const std::string& url, const std::string& caFile) {
        StreamRequest r;
        r.url = client::StreamUrl::parse(url);
        r.caFile = caFile;
        r.cloud.volume = "blob";
        r.cloud.samples = kCloudSamples;
        r.stop = SampleCountStop{300000};
        r.targetIntervalMs = 20;
        r.timeout = std::chrono::seconds(10);
        r.maxReconnects = 0;
        return r;
    }

    std::string url(const std::string& scheme, const std::string& host = "127.0.0.1") {
        return scheme + "://" + host + ":" + std::to_string(port) + "/api/v1/volumes/blob";
    }

    /// Starts the server again with `cert` (for the shared key), listening
    /// on `bind`.
    void restart(const std::filesystem::path& cert, const std::string& bind = "127.0.0.1") {
        server->stop();
        server::ServerConfig config;
        config.dataDir = dataDir;
        config.cacheDir = cacheDir;
        config.bind = bind;
        config.port = 0;
        config.limits = testLimits();
        config.tlsCert = cert;
        config.tlsKey = certificates().key;
        server = std::make_unique<server::HttpServer>(config, *log);
        server->start();
        port = server->port();
    }

    /// The message of the ConnectFailed a stream of `r` ends with, or "".
    std::string refusal(const StreamRequest& r) {
        ProgressiveView view(settings("refused"));
        try {
            ViewSession(r, view).run();
        } catch (const ConnectFailed& e) {
            return e.what();
        }
        ADD_FAILURE() << "the stream was not refused";
        return "";
    }

    TempDir out;
};

TEST_F(Tls, TheNativeClientStreamsOverWssToItsStopRule) {
    startServer();
    for (const std::string scheme : {"https", "wss"}) {
        SCOPED_TRACE(scheme);
        const ViewSettings v = settings(scheme);
        ProgressiveView view(v);
        const SessionResult r =
            ViewSession(request(url(scheme), certificates().ca.string()), view).run();
        EXPECT_EQ(r.reason, DoneReason::StopRuleMet);
        EXPECT_EQ(r.samples, wholeChunkEnd(kCloudSamples, 300000));
        EXPECT_EQ(r.reconnects, 0);
        // The image is the offline accumulation of the same prefix.
        const PointCloud cloud = readCloud(cacheDir / "clouds" / (r.cloud + ".mcpc"), r.samples);
        const Camera camera(cloud.header().volume, v.view, v.size);
        Accumulator reference(v.size);
        reference.add(cloud.header(), cloud.positions(), camera);
        EXPECT_EQ(view.accumulator().total(), reference.total());
        const auto a = view.accumulator().counts(), b = reference.counts();
        EXPECT_TRUE(std::equal(a.begin(), a.end(), b.begin(), b.end())) << "counts differ";
    }
    EXPECT_EQ(metric("mcvr_streams_done_total{reason=\"stop_rule\"}"), 2);
}

TEST_F(Tls, TheHostNameIsCheckedAgainstTheCertificate) {
    startServer();
    // localhost is in the certificate too; 127.0.0.2 reaches a server
    // listening on every address but is not.
    restart(certificates().cert, "0.0.0.0");
    ProgressiveView view(settings("localhost"));
    const SessionResult r =
        ViewSession(request(url("https", "localhost"), certificates().ca.string()), view).run();
    EXPECT_EQ(r.reason, DoneReason::StopRuleMet);
    const std::string message =
        refusal(request(url("https", "127.0.0.2"), certificates().ca.string()));
    EXPECT_NE(message.find("127.0.0.2"), std::string::npos) << message;
    EXPECT_NE(message.find("IP address mismatch"), std::string::npos) << message;
}

TEST_F(Tls, AClientWithoutTheCaIsRefusedClearly) {
    startServer();
    for (const std::string& ca : {std::string(), certificates().otherCa.string()}) {
        SCOPED_TRACE(ca.empty() ? "the system's store" : "another CA");
        const std::string message = refusal(request(url("https"), ca));
        EXPECT_NE(message.find("127.0.0.1:" + std::to_string(port)), std::string::npos) << message;
        EXPECT_NE(message.find("is not trusted"), std::string::npos) << message;
        EXPECT_NE(message.find("--ca-file"), std::string::npos) << message;
    }
    // The server counts and logs the handshakes the clients gave up.
    EXPECT_GE(metric("mcvr_http_connections_closed_total{reason=\"tls_handshake\"}"), 1);
    EXPECT_TRUE(logHas("the TLS handshake failed"));
}

TEST_F(Tls, AnExpiredCertificateIsRefused) {
    startServer();
    restart(certificates().expiredCert);
    const std::string message = refusal(request(url("https"), certificates().ca.string()));
    EXPECT_NE(message.find("certificate has expired"), std::string::npos) << message;
    EXPECT_THROW(httpsRequest(port, "/healthz", certificates().ca.string()), std::exception);
}

TEST_F(Tls, PlainHttpToTheTlsPortIsToldAndCounted) {
    startServer();
    const HttpReply plain = httpGet(port, "/healthz");
    EXPECT_EQ(plain.status, 400);
    EXPECT_NE(plain.body.find("https://"), std::string::npos) << plain.body;
    // Bytes that are neither TLS nor HTTP end the same way, and nothing else.
    RawConnection raw(port);
    raw.send(std::string("\x01\x02\x03\x04garbage\r\n\r\n", 15));
    bool closed = false;
    raw.readUntilClosed(std::chrono::seconds(5), &closed);
    EXPECT_TRUE(closed);
    EXPECT_EQ(metric("mcvr_http_connections_closed_total{reason=\"tls_required\"}"), 2);
    EXPECT_TRUE(logHas("a plain HTTP request came to the HTTPS port"));
    EXPECT_EQ(get("/healthz").status, 200);
}

TEST_F(Tls, AHandshakeThatNeverComesTimesOut) {
    auto limits = testLimits();
    startServer(limits);
    RawConnection silent(port);
    bool closed = false;
    silent.readUntilClosed(limits.readTimeout + std::chrono::seconds(5), &closed);
    EXPECT_TRUE(closed) << "a connection that never starts its handshake stays open";
    EXPECT_TRUE(logHas("the TLS handshake did not finish within the read timeout"));
}

TEST_F(Tls, AnHttpsUrlNeverFallsBackToPlain) {
    tls = false;
    startServer();
    const std::string message = refusal(request(url("https"), certificates().ca.string()));
    EXPECT_NE(message.find("TLS handshake"), std::string::npos) << message;
    EXPECT_LE(metric("mcvr_streams_total"), 0);
}

TEST(TlsContext, UnusableFilesAreNamedAtStartUp) {
    const auto& c = certificates();
    TempDir dir;
    const auto missing = dir.path() / "missing.pem";
    const auto text = dir.path() / "text.pem";
    writeFile(text, "not a certificate\n");
    auto message = [](const std::filesystem::path& cert, const std::filesystem::path& key) {
        try {
            server::makeServerTlsContext(cert, key);
        } catch (const Error& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_NE(message(missing, c.key).find(missing.string()), std::string::npos);
    EXPECT_NE(message(c.cert, missing).find(missing.string()), std::string::npos);
    EXPECT_NE(message(text, c.key).find(text.string() + " is not a usable TLS certificate"),
              std::string::npos);
    EXPECT_NE(message(c.cert, text).find(text.string() + " is not a usable TLS key"),
              std::string::npos);
    // A key of another certificate: the CA's.
    const std::string mismatch = message(c.cert, c.dir.path() / "ca.key");
    EXPECT_NE(mismatch.find("is not the key of the certificate"), std::string::npos) << mismatch;
    EXPECT_EQ(message(c.cert, c.key), "no error");
}

TEST(TlsContext, OnlyTls12AndLaterWithAeadCiphersAndNoCompression) {
    const auto ctx = server::makeServerTlsContext(certificates().cert, certificates().key);
    SSL_CTX* native = ctx->native_handle();
    EXPECT_EQ(SSL_CTX_get_min_proto_version(native), TLS1_2_VERSION);
    const uint64_t options = SSL_CTX_get_options(native);
    EXPECT_TRUE(options & SSL_OP_NO_COMPRESSION);
    EXPECT_TRUE(options & SSL_OP_NO_RENEGOTIATION);
    STACK_OF(SSL_CIPHER)* ciphers = SSL_CTX_get_ciphers(native);
    ASSERT_NE(ciphers, nullptr);
    for (int i = 0; i < sk_SSL_CIPHER_num(ciphers); ++i) {
        const SSL_CIPHER* cipher = sk_SSL_CIPHER_value(ciphers, i);
        const std::string name = SSL_CIPHER_get_name(cipher);
        SCOPED_TRACE(name);
        EXPECT_TRUE(SSL_CIPHER_is_aead(cipher));
        const int kx = SSL_CIPHER_get_kx_nid(cipher);
        // TLS 1.3 suites name no key exchange of their own (always ephemeral).
        EXPECT_TRUE(kx == NID_kx_ecdhe || kx == NID_kx_any) << OBJ_nid2sn(kx);
    }
}

}  // namespace
}  // namespace mcvr::test
