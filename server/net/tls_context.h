#pragma once
// The server's TLS settings, made once at start-up from a certificate chain
// and its private key (PEM files): TLS 1.2 and 1.3 only, no compression, no
// renegotiation, and for TLS 1.2 only ECDHE key exchange with AEAD ciphers
// (TLS 1.3 keeps OpenSSL's suites, all of which are both).

#include <filesystem>
#include <memory>

#include <boost/asio/ssl/context.hpp>

namespace mcvr::server {

/// The TLS 1.2 cipher suites the server offers, in its order of preference.
inline constexpr const char* kTls12Ciphers =
    "ECDHE-ECDSA-AES128-GCM-SHA256:ECDHE-RSA-AES128-GCM-SHA256:"
    "ECDHE-ECDSA-AES256-GCM-SHA384:ECDHE-RSA-AES256-GCM-SHA384:"
    "ECDHE-ECDSA-CHACHA20-POLY1305:ECDHE-RSA-CHACHA20-POLY1305";

/// A server context for `certFile` (the certificate, then any
/// intermediates) and `keyFile`. Throws Error naming the file that cannot
/// be read or parsed, or saying that the key is not the certificate's.
std::unique_ptr<boost::asio::ssl::context> makeServerTlsContext(
    const std::filesystem::path& certFile, const std::filesystem::path& keyFile);

}  // namespace mcvr::server
