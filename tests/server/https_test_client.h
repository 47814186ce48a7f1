#pragma once
// The TLS side of the server tests' clients: a blocking TLS connection to
// the server on loopback that trusts only a given CA and checks that the
// certificate names 127.0.0.1, and one HTTPS request over it.

#include <string>

#include <boost/asio/ssl.hpp>
#include <boost/beast/ssl/ssl_stream.hpp>

#include "tests/server/http_test_client.h"

namespace mcvr::test {

namespace ssl = boost::asio::ssl;
using TlsSocket = boost::beast::ssl_stream<net::ip::tcp::socket>;

/// A client context that trusts `caFile` alone (TLS 1.2 and later).
inline ssl::context testClientTls(const std::string& caFile) {
    ssl::context ctx(ssl::context::tls_client);
    SSL_CTX_set_min_proto_version(ctx.native_handle(), TLS1_2_VERSION);
    ctx.set_verify_mode(ssl::verify_peer);
    ctx.load_verify_file(caFile);
    return ctx;
}

/// Connects `stream` to the server's `port` on loopback and makes the TLS
/// handshake, verifying the server as 127.0.0.1; throws on failure.
inline void connectTls(TlsSocket& stream, uint16_t port) {
    stream.next_layer().connect({net::ip::make_address("127.0.0.1"), port});
    stream.set_verify_callback(ssl::host_name_verification("127.0.0.1"));
    stream.handshake(ssl::stream_base::client);
}

/// One HTTPS request on a fresh connection that trusts `caFile`.
inline HttpReply httpsRequest(uint16_t port, const std::string& target, const std::string& caFile,
                              const HeaderList& headers = {},
                              bhttp::verb method = bhttp::verb::get) {
    net::io_context io;
    ssl::context tls = testClientTls(caFile);
    TlsSocket stream(io, tls);
    connectTls(stream, port);
    return exchange(stream, target, headers, method);
}

}  // namespace mcvr::test
