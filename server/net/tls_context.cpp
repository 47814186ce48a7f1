#include "server/net/tls_context.h"

#include <fstream>
#include <string>

#include <openssl/err.h>
#include <openssl/ssl.h>
#include <openssl/x509.h>

#include "core/util/error.h"

namespace mcvr::server {
namespace ssl = boost::asio::ssl;

namespace {

/// OpenSSL's reason for the last failure still queued, else `ec`'s message.
std::string openSslReason(const boost::system::error_code& ec) {
    const unsigned long e = ERR_get_error();
    ERR_clear_error();
    if (e == 0) return ec ? ec.message() : "unknown error";
    const char* reason = ERR_reason_error_string(e);
    return reason ? reason : ec.message();
}

void requireReadable(const std::filesystem::path& file, const char* what) {
    std::ifstream in(file);
    if (!in)
        throw Error("cannot read the TLS " + std::string(what) + " file " + file.string() +
                    ": it does not exist or is not readable");
}

[[noreturn]] void badFile(const std::filesystem::path& file, const char* what,
                          const boost::system::error_code& ec) {
    throw Error(file.string() + " is not a usable TLS " + std::string(what) + " (" +
                openSslReason(ec) + "): give a PEM file (-----BEGIN ...-----)");
}

void restrictProtocols(ssl::context& ctx) {
    ctx.set_options(ssl::context::default_workarounds | ssl::context::no_sslv2 |
                    ssl::context::no_sslv3 | ssl::context::no_tlsv1 | ssl::context::no_tlsv1_1 |
                    ssl::context::no_compression | ssl::context::single_dh_use);
    SSL_CTX* native = ctx.native_handle();
    SSL_CTX_set_min_proto_version(native, TLS1_2_VERSION);
    SSL_CTX_set_options(native, SSL_OP_NO_RENEGOTIATION | SSL_OP_CIPHER_SERVER_PREFERENCE);
    if (SSL_CTX_set_cipher_list(native, kTls12Ciphers) != 1)
        throw Error("OpenSSL accepts none of the TLS 1.2 ciphers " + std::string(kTls12Ciphers));
}

[[noreturn]] void mismatch(const std::filesystem::path& certFile,
                           const std::filesystem::path& keyFile) {
    throw Error("the TLS key " + keyFile.string() + " is not the key of the certificate " +
                certFile.string() + ": give the key the certificate was made for");
}

}  // namespace

std::unique_ptr<ssl::context> makeServerTlsContext(const std::filesystem::path& certFile,
                                                   const std::filesystem::path& keyFile) {
    requireReadable(certFile, "certificate");
    requireReadable(keyFile, "key");
    auto ctx = std::make_unique<ssl::context>(ssl::context::tls_server);
    restrictProtocols(*ctx);
    boost::system::error_code ec;
    ERR_clear_error();
    ctx->use_certificate_chain_file(certFile.string(), ec);
    if (ec) badFile(certFile, "certificate", ec);
    ctx->use_private_key_file(keyFile.string(), ssl::context::pem, ec);
    // OpenSSL checks the key against the certificate as it loads it.
    if (ec && ec.category() == boost::asio::error::get_ssl_category() &&
        ERR_GET_REASON(static_cast<unsigned long>(ec.value())) == X509_R_KEY_VALUES_MISMATCH)
        mismatch(certFile, keyFile);
    if (ec) badFile(keyFile, "key", ec);
    if (SSL_CTX_check_private_key(ctx->native_handle()) != 1) mismatch(certFile, keyFile);
    ERR_clear_error();
    return ctx;
}

}  // namespace mcvr::server
