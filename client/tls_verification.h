#pragma once
// How the client trusts a TLS server: the CA certificates it accepts (a
// file, or the system's store), the name the server's certificate must
// carry (a host name, sent as SNI too, or an IP address), and why a
// verification failed, in words a user can act on.

#include <string>

#include <boost/asio/ssl/context.hpp>

namespace mcvr::client {

/// A client context (TLS 1.2 and later) that verifies the server's
/// certificate against `caFile` (PEM), or the system's store when it is
/// empty. Throws ArgumentError naming a CA file that cannot be used.
boost::asio::ssl::context clientTlsContext(const std::string& caFile);

/// Makes the connection `ssl` send `host` as SNI (unless it is an IP
/// address) and accept only a certificate issued for it.
void expectServerName(SSL* ssl, const std::string& host);

/// Why the server's certificate was refused ("certificate has expired",
/// "hostname mismatch"), or "" when it was not (the handshake failed for
/// another reason).
std::string certificateFailure(const SSL* ssl);

}  // namespace mcvr::client
