#include "client/tls_verification.h"

#include <fstream>

#include <openssl/err.h>
#include <openssl/ssl.h>
#include <openssl/x509_vfy.h>

#include <boost/asio/ip/address.hpp>

#include "core/util/error.h"

namespace mcvr::client {
namespace ssl = boost::asio::ssl;

ssl::context clientTlsContext(const std::string& caFile) {
    ssl::context ctx(ssl::context::tls_client);
    ctx.set_options(ssl::context::default_workarounds | ssl::context::no_compression);
    SSL_CTX_set_min_proto_version(ctx.native_handle(), TLS1_2_VERSION);
    ctx.set_verify_mode(ssl::verify_peer);
    boost::system::error_code ec;
    if (caFile.empty()) {
        ctx.set_default_verify_paths(ec);
        if (ec) throw Error("cannot read the system's CA certificates: " + ec.message());
        return ctx;
    }
    if (!std::ifstream(caFile))
        throw ArgumentError("--ca-file " + caFile + ": the file does not exist or is not readable");
    ctx.load_verify_file(caFile, ec);
    ERR_clear_error();
    if (ec)
        throw ArgumentError("--ca-file " + caFile + ": not a PEM file of CA certificates (" +
                            ec.message() + ")");
    return ctx;
}

void expectServerName(SSL* ssl, const std::string& host) {
    X509_VERIFY_PARAM* param = SSL_get0_param(ssl);
    boost::system::error_code notAddress;
    boost::asio::ip::make_address(host, notAddress);
    if (!notAddress) {
        X509_VERIFY_PARAM_set1_ip_asc(param, host.c_str());
        return;
    }
    X509_VERIFY_PARAM_set_hostflags(param, X509_CHECK_FLAG_NO_PARTIAL_WILDCARDS);
    X509_VERIFY_PARAM_set1_host(param, host.c_str(), host.size());
    SSL_set_tlsext_host_name(ssl, host.c_str());
}

std::string certificateFailure(const SSL* ssl) {
    const long result = SSL_get_verify_result(ssl);
    if (result == X509_V_OK) return "";
    return X509_verify_cert_error_string(result);
}

}  // namespace mcvr::client
