#pragma once
// Certificates for the TLS tests, made at test time with the `openssl`
// command in a temporary folder: a CA, a server certificate it signed for
// 127.0.0.1 and localhost (subjectAltName), the same server key under an
// expired certificate, and a second CA that signed none of them.

#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>

#include "tests/core/volume/volume_test_files.h"
#include "tests/support/child_process.h"

namespace mcvr::test {

struct TestCertificates {
    TempDir dir;
    std::filesystem::path ca, otherCa;  ///< PEM CA certificates (--ca-file)
    std::filesystem::path cert, key;    ///< the server's chain and key (serve --tls-cert/--tls-key)
    std::filesystem::path expiredCert;  ///< `key`'s certificate, expired yesterday

    /// One set for the whole test process (key generation is the slow part).
    static const TestCertificates& shared() {
        static const std::unique_ptr<TestCertificates> made = make();
        return *made;
    }

  private:
    static void run(const std::string& args) {
        const ProgramRun r = runProgram("openssl", args);
        if (r.exitCode != 0) throw std::runtime_error("openssl " + args + " failed:\n" + r.output);
    }

    static std::string quoted(const std::filesystem::path& p) {
        std::string q = "'";
        q += p.string();
        q += '\'';
        return q;
    }

    /// A self-signed CA certificate `name`.pem with its key `name`.key.
    void makeCa(const std::string& name) {
        const auto d = dir.path();
        run("req -x509 -newkey ec -pkeyopt ec_paramgen_curve:P-256 -nodes -days 2 -subj /CN=" +
            name +
            " -addext basicConstraints=critical,CA:TRUE -addext "
            "keyUsage=critical,keyCertSign,cRLSign -keyout " +
            quoted(d / (name + ".key")) + " -out " + quoted(d / (name + ".pem")));
    }

    /// The server's certificate, signed by the CA, valid for `days` (-1: expired).
    void signServer(const std::filesystem::path& out, int days) {
        const auto d = dir.path();
        run("x509 -req -in " + quoted(d / "server.csr") + " -CA " + quoted(ca) + " -CAkey " +
            quoted(d / "ca.key") + " -set_serial " + std::to_string(days + 100) + " -days " +
            std::to_string(days) + " -extfile " + quoted(d / "server.ext") + " -out " +
            quoted(out));
    }

    static std::unique_ptr<TestCertificates> make() {
        auto c = std::make_unique<TestCertificates>();
        const auto d = c->dir.path();
        c->makeCa("ca");
        c->makeCa("other-ca");
        c->ca = d / "ca.pem";
        c->otherCa = d / "other-ca.pem";
        c->key = d / "server.key";
        run("req -newkey ec -pkeyopt ec_paramgen_curve:P-256 -nodes -subj /CN=localhost -keyout " +
            quoted(c->key) + " -out " + quoted(d / "server.csr"));
        writeFile(d / "server.ext",
                  "subjectAltName=IP:127.0.0.1,DNS:localhost\nbasicConstraints=CA:FALSE\n"
                  "extendedKeyUsage=serverAuth\n");
        c->cert = d / "server.pem";
        c->expiredCert = d / "expired.pem";
        c->signServer(c->cert, 1);
        c->signServer(c->expiredCert, -1);
        return c;
    }
};

}  // namespace mcvr::test
