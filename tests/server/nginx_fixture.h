#pragma once
// docker/nginx.conf run by the tests on loopback, as compose.yaml runs it:
// the shipped file with its upstream, port and paths replaced (each
// replacement fails when the file no longer holds what it replaces, so that
// the tests follow the shipped file), started as one nginx process under
// the test's user and stopped gracefully.

#include <netinet/in.h>
#include <sys/socket.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "tests/server/http_test_client.h"
#include "tests/support/child_process.h"

namespace mcvr::test {

inline const char* const kNginx = "/usr/sbin/nginx";

/// Why a test of nginx skips on this machine, or "" where nginx is there.
inline std::string nginxMissing() {
    if (std::filesystem::exists(kNginx)) return "";
    return std::string(kNginx) + " is not installed (scripts/install-deps.sh installs nginx)";
}

/// A free loopback port: bound to port 0, read, released. nginx needs a port
/// number in its configuration, so the test cannot let it choose.
inline uint16_t freePort() {
    const int fd = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t length = sizeof a;
    if (fd < 0 || bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
        getsockname(fd, reinterpret_cast<sockaddr*>(&a), &length) != 0)
        throw std::runtime_error("no free loopback port");
    close(fd);
    return ntohs(a.sin_port);
}

/// `text` with its one `from` replaced by `to`; throws when docker/nginx.conf
/// no longer holds `from` exactly once, so that the test follows the shipped file.
inline void replaceOne(std::string& text, const std::string& from, const std::string& to) {
    const size_t at = text.find(from);
    if (at == std::string::npos || text.find(from, at + 1) != std::string::npos)
        throw std::runtime_error("docker/nginx.conf: expected one '" + from + "'");
    text.replace(at, from.size(), to);
}

/// The shipped upstream line, whose name compose.yaml's DNS answers with
/// every replica's address.
inline const std::string kUpstreamServer = "server server:8080 max_fails=1 fail_timeout=10s;";

/// docker/nginx.conf as compose.yaml runs it, on loopback: one upstream
/// server line per port of `upstreams` (with the shipped line's parameters),
/// its port `listen`, every path inside `dir`, and one process under the
/// test's user (master_process off), so that the cache folder needs no
/// other owner.
inline std::string nginxConfig(const std::filesystem::path& dir, uint16_t listen,
                               const std::vector<uint16_t>& upstreams) {
    std::ifstream in(std::filesystem::path(MCVR_SOURCE_DIR) / "docker/nginx.conf");
    std::string conf(std::istreambuf_iterator<char>(in), {});
    const std::string d = dir.string();
    std::string servers;
    for (const uint16_t port : upstreams) {
        std::string line = kUpstreamServer;
        replaceOne(line, "server:8080", "127.0.0.1:" + std::to_string(port));
        servers += (servers.empty() ? "" : "\n    ") + line;
    }
    replaceOne(conf, kUpstreamServer, servers);
    replaceOne(conf, "listen 8080;", "listen 127.0.0.1:" + std::to_string(listen) + ";");
    replaceOne(conf, "/var/cache/nginx/clouds", d + "/cache");
    replaceOne(conf, "max_size=20g", "max_size=256m");
    replaceOne(conf, "events { worker_connections 1024; }",
               "daemon off;\nmaster_process off;\npid " + d + "/nginx.pid;\nerror_log " + d +
                   "/error.log info;\nevents { worker_connections 512; }");
    replaceOne(conf, "\nhttp {\n",
               "\nhttp {\n  access_log " + d + "/access.log;\n  client_body_temp_path " + d +
                   "/body;\n  proxy_temp_path " + d + "/proxy;\n  fastcgi_temp_path " + d +
                   "/fastcgi;\n  uwsgi_temp_path " + d + "/uwsgi;\n  scgi_temp_path " + d +
                   "/scgi;\n");
    return conf;
}

/// One nginx on loopback in front of `upstreams`, over a folder of its own.
class NginxProxy {
  public:
    /// Starts nginx and waits until it answers /healthz (which it passes on:
    /// an upstream must be up). Throws when nginx does not answer in 10 s.
    void start(const std::filesystem::path& dir, const std::vector<uint16_t>& upstreams) {
        dir_ = dir;
        port_ = freePort();
        const auto conf = dir / "nginx.conf";
        std::ofstream(conf) << nginxConfig(dir, port_, upstreams);
        child_ = startChild(
            kNginx, {"-p", dir.string(), "-e", (dir / "error.log").string(), "-c", conf.string()});
        waitUntilListening();
    }

    /// Stops nginx gracefully (requests finish, then it exits); its exit
    /// code, 0 when it stopped cleanly.
    int stop() {
        if (child_.pid <= 0) return 0;
        kill(child_.pid, SIGQUIT);
        const int code = waitExit(child_.pid, std::chrono::seconds(10));
        std::fclose(child_.err);
        child_ = {};
        return code;
    }
    ~NginxProxy() { stop(); }

    uint16_t port() const { return port_; }

    std::string errorLog() const {
        std::ifstream in(dir_ / "error.log");
        return std::string(std::istreambuf_iterator<char>(in), {});
    }

  private:
    void waitUntilListening() {
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
        while (std::chrono::steady_clock::now() < deadline) {
            try {
                if (httpGet(port_, "/healthz").status == 200) return;
            } catch (const std::exception&) {
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
        throw std::runtime_error("nginx did not answer on port " + std::to_string(port_) + ": " +
                                 errorLog());
    }

    std::filesystem::path dir_;
    uint16_t port_ = 0;
    Child child_;
};

}  // namespace mcvr::test
