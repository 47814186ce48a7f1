#pragma once
// A small blocking HTTP client for the server tests (Boost.Beast over a real
// loopback socket), and a raw connection for sending bytes no well-behaved
// client would send.

#include <netinet/in.h>

#include <chrono>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/read.hpp>
#include <boost/asio/write.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/http.hpp>

namespace mcvr::test {

namespace net = boost::asio;
namespace bhttp = boost::beast::http;

struct HttpReply {
    int status = 0;
    std::map<std::string, std::string> headers;  ///< lower-case names
    std::string body;

    std::string header(const std::string& name) const {
        auto it = headers.find(name);
        return it == headers.end() ? "" : it->second;
    }
};

using HeaderList = std::vector<std::pair<std::string, std::string>>;

inline std::string lower(std::string s) {
    for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

/// Connects `socket` to the server on loopback from `source`: Linux routes
/// all of 127.0.0.0/8 to the loopback interface, so a test can be many
/// clients, each with an address of its own.
/// The port is chosen at connect, as for an unbound socket, so that
/// thousands of connections do not run out of ports held in TIME_WAIT.
inline void connectFrom(net::ip::tcp::socket& socket, const std::string& source, uint16_t port) {
    if (!socket.is_open()) socket.open(net::ip::tcp::v4());
    if (source != "127.0.0.1") {
        socket.set_option(
            net::detail::socket_option::boolean<IPPROTO_IP, IP_BIND_ADDRESS_NO_PORT>(true));
        socket.bind({net::ip::make_address(source), 0});
    }
    socket.connect({net::ip::make_address("127.0.0.1"), port});
}

/// Writes one request on `stream` (Connection: close) and reads its reply.
template <class SyncStream>
HttpReply exchange(SyncStream& stream, const std::string& target, const HeaderList& headers,
                   bhttp::verb method) {
    bhttp::request<bhttp::string_body> req{method, target, 11};
    req.set(bhttp::field::host, "127.0.0.1");
    for (const auto& [k, v] : headers) req.set(k, v);
    req.keep_alive(false);
    bhttp::write(stream, req);
    boost::beast::flat_buffer buffer;
    bhttp::response_parser<bhttp::string_body> parser;
    parser.body_limit(boost::none);
    parser.skip(method == bhttp::verb::head);
    bhttp::read(stream, buffer, parser);
    HttpReply reply;
    reply.status = int(parser.get().result_int());
    for (const auto& f : parser.get())
        reply.headers[lower(std::string(f.name_string()))] = f.value();
    reply.body = parser.get().body();
    return reply;
}

/// One request on a fresh connection from `source`.
inline HttpReply httpRequest(uint16_t port, const std::string& target,
                             const HeaderList& headers = {}, bhttp::verb method = bhttp::verb::get,
                             const std::string& source = "127.0.0.1") {
    net::io_context io;
    net::ip::tcp::socket socket(io);
    connectFrom(socket, source, port);
    return exchange(socket, target, headers, method);
}

inline HttpReply httpGet(uint16_t port, const std::string& target, const HeaderList& headers = {}) {
    return httpRequest(port, target, headers);
}

/// A raw TCP connection to the server.
class RawConnection {
  public:
    explicit RawConnection(uint16_t port) : socket_(io_) {
        socket_.connect({net::ip::make_address("127.0.0.1"), port});
    }
    /// With a receive buffer of `receiveBytes`, set before connecting so that
    /// the window the connection agrees on follows it.
    /// From the loopback address `source` (connectFrom).
    RawConnection(uint16_t port, const std::string& source) : socket_(io_) {
        connectFrom(socket_, source, port);
    }
    RawConnection(uint16_t port, int receiveBytes) : socket_(io_) {
        socket_.open(net::ip::tcp::v4());
        socket_.set_option(net::socket_base::receive_buffer_size(receiveBytes));
        socket_.connect({net::ip::make_address("127.0.0.1"), port});
    }
    void send(const std::string& bytes) { net::write(socket_, net::buffer(bytes)); }

    /// Everything the server sends until it closes the connection, or what
    /// came within `limit` if it does not (then *closed is false).
    std::string readUntilClosed(std::chrono::milliseconds limit, bool* closed = nullptr) {
        std::string all;
        socket_.non_blocking(true);
        const auto deadline = std::chrono::steady_clock::now() + limit;
        char buffer[65536];
        while (std::chrono::steady_clock::now() < deadline) {
            boost::system::error_code ec;
            const size_t n = socket_.read_some(net::buffer(buffer), ec);
            if (ec == net::error::would_block) {
                std::this_thread::sleep_for(std::chrono::milliseconds(5));
                continue;
            }
            if (ec) {
                if (closed) *closed = true;
                return all;
            }
            all.append(buffer, n);
        }
        if (closed) *closed = false;
        return all;
    }
    net::ip::tcp::socket& socket() { return socket_; }

  private:
    net::io_context io_;
    net::ip::tcp::socket socket_;
};

}  // namespace mcvr::test
