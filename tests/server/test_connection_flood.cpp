// A denial of service with a few hundred sockets, on loopback: 300
// half-sent requests that reconnect whenever the server closes them, and
// 256 idle WebSockets (/render/ws with no view, /stream after hello) that
// answer the server's pings and reconnect too, from a few attacking
// addresses (127.0.0.2 ... 127.0.0.8). A normal client on 127.0.0.1 renders
// and asks /healthz meanwhile; its latencies are printed. Without the
// per-client shares (the server as it was) the attack holds every place
// under the connection limit and the normal client gets 503; with them the
// attackers hold at most their shares, and the normal client is answered
// within a second.

#include <netinet/in.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <functional>
#include <memory>
#include <optional>

#include <boost/asio/steady_timer.hpp>
#include <boost/beast/websocket.hpp>

#include "protocol/protocol.h"
#include "tests/server/server_fixture.h"

namespace mcvr::test {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using tcp = net::ip::tcp;
namespace websocket = boost::beast::websocket;

/// Connections an attacker keeps up from its own loopback addresses, each
/// made again `delay` after the server closed or refused it.
class Attack {
  public:
    explicit Attack(uint16_t port, std::chrono::milliseconds delay)
        : port_(port), delay_(delay), work_(net::make_work_guard(io_)) {}
    ~Attack() {
        io_.stop();
        if (thread_.joinable()) thread_.join();
    }

    /// `n` requests from `source` whose header never ends.
    void halfSent(const std::string& source, int n);
    /// `n` WebSockets to `target` from `source` that ask for nothing; with
    /// `hello`, a stream's hello first.
    void idleSockets(const std::string& source, const std::string& target, bool hello, int n);
    void start() {
        thread_ = std::thread([this] { io_.run(); });
    }

    std::atomic<uint64_t> connects{0}, refused{0}, upgraded{0};
    void print() const {
        std::printf("attack: %llu connections, %llu refused, %llu WebSockets upgraded\n",
                    (unsigned long long)connects.load(), (unsigned long long)refused.load(),
                    (unsigned long long)upgraded.load());
    }

  private:
    struct HalfSent;
    struct IdleSocket;
    void open(tcp::socket& socket, const std::string& source) {
        socket.open(tcp::v4());
        socket.set_option(
            net::detail::socket_option::boolean<IPPROTO_IP, IP_BIND_ADDRESS_NO_PORT>(true));
        socket.bind({net::ip::make_address(source), 0});
    }
    tcp::endpoint server() const { return {net::ip::make_address("127.0.0.1"), port_}; }

    uint16_t port_;
    std::chrono::milliseconds delay_;
    net::io_context io_;
    net::executor_work_guard<net::io_context::executor_type> work_;
    std::thread thread_;
};

struct Attack::HalfSent : std::enable_shared_from_this<HalfSent> {
    HalfSent(Attack& owner, std::string from)
        : a(owner), source(std::move(from)), socket(owner.io_), timer(owner.io_) {}
    void connect() {
        socket = tcp::socket(a.io_);
        a.open(socket, source);
        answered = false;
        socket.async_connect(a.server(), [self = shared_from_this()](boost::system::error_code ec) {
            if (ec) return self->later();
            ++self->a.connects;
            net::async_write(self->socket, net::buffer(kHead),
                             [self](boost::system::error_code written, size_t) {
                                 written ? self->later() : self->read();
                             });
        });
    }
    void read() {
        socket.async_read_some(net::buffer(bytes), [self = shared_from_this()](
                                                       boost::system::error_code ec, size_t n) {
            if (ec) return self->later();
            if (!self->answered &&
                std::string_view(self->bytes.data(), n).find(" 503 ") != std::string_view::npos)
                ++self->a.refused;
            self->answered = true;
            self->read();
        });
    }
    void later() {
        boost::system::error_code ignored;
        socket.close(ignored);
        timer.expires_after(a.delay_);
        timer.async_wait([self = shared_from_this()](boost::system::error_code ec) {
            if (!ec) self->connect();
        });
    }

    static constexpr std::string_view kHead =
        "GET /api/v1/volumes HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Never-Ends: ";
    Attack& a;
    std::string source;
    tcp::socket socket;
    net::steady_timer timer;
    std::array<char, 4096> bytes{};
    bool answered = false;
};

struct Attack::IdleSocket : std::enable_shared_from_this<IdleSocket> {
    IdleSocket(Attack& owner, std::string from, std::string to, bool withHello)
        : a(owner),
          source(std::move(from)),
          target(std::move(to)),
          hello(withHello),
          timer(owner.io_) {}
    void connect() {
        ws.emplace(a.io_);
        a.open(ws->next_layer(), source);
        ws->next_layer().async_connect(
            a.server(), [self = shared_from_this()](boost::system::error_code ec) {
                if (ec) return self->later();
                ++self->a.connects;
                self->ws->async_handshake("127.0.0.1", self->target,
                                          [self](boost::system::error_code shaken) {
                                              if (shaken) ++self->a.refused;
                                              shaken ? self->later() : self->upgradedNow();
                                          });
            });
    }
    void upgradedNow() {
        ++a.upgraded;
        if (!hello) return read();
        message = protocol::serialize(protocol::Hello{protocol::kProtocolVersion, "flood/1"});
        ws->text(true);
        ws->async_write(net::buffer(message),
                        [self = shared_from_this()](boost::system::error_code ec, size_t) {
                            ec ? self->later() : self->read();
                        });
    }
    // Reading answers the server's pings: the connection looks alive.
    void read() {
        ws->async_read(buffer, [self = shared_from_this()](boost::system::error_code ec, size_t) {
            if (ec) return self->later();
            self->buffer.consume(self->buffer.size());
            self->read();
        });
    }
    void later() {
        boost::system::error_code ignored;
        ws->next_layer().close(ignored);
        timer.expires_after(a.delay_);
        timer.async_wait([self = shared_from_this()](boost::system::error_code ec) {
            if (!ec) self->connect();
        });
    }

    Attack& a;
    std::string source, target;
    bool hello;
    std::optional<websocket::stream<tcp::socket>> ws;
    net::steady_timer timer;
    boost::beast::flat_buffer buffer;
    std::string message;
};

void Attack::halfSent(const std::string& source, int n) {
    for (int i = 0; i < n; ++i) {
        auto c = std::make_shared<HalfSent>(*this, source);
        net::post(io_, [c] { c->connect(); });
    }
}

void Attack::idleSockets(const std::string& source, const std::string& target, bool hello, int n) {
    for (int i = 0; i < n; ++i) {
        auto c = std::make_shared<IdleSocket>(*this, source, target, hello);
        net::post(io_, [c] { c->connect(); });
    }
}

/// The normal client's requests while the attack runs: latency in ms of each
/// answer, and the answers that were not 200.
struct Latencies {
    std::vector<double> health, render;
    int failed = 0;
    std::string firstFailure;

    static double percentile(std::vector<double> v, double p) {
        if (v.empty()) return 0;
        std::sort(v.begin(), v.end());
        return v[std::min(v.size() - 1, size_t(p * double(v.size())))];
    }
    static double max(const std::vector<double>& v) {
        return v.empty() ? 0 : *std::max_element(v.begin(), v.end());
    }
    int answered() const { return int(health.size() + render.size()); }
    void print(const char* what) const {
        std::printf(
            "%s: %d of %d requests answered 200; /healthz median %.1f ms, max %.1f ms; "
            "render median %.1f ms, max %.1f ms\n",
            what, answered(), answered() + failed, percentile(health, 0.5), max(health),
            percentile(render, 0.5), max(render));
    }
};

class ConnectionFlood : public ServerFixture {
  protected:
    static constexpr const char* kRender =
        "/api/v1/volumes/blob/render?width=32&height=32&samples=20000&azimuth=";

    void SetUp() override {
        ServerFixture::SetUp();
        renderLimits.cloudSamples = uint64_t(1) << 18;
    }

    /// The server's own limits, shortened only where a test must not wait.
    void startWith(bool shares) {
        server::HttpServerLimits l;
        l.shutdownTimeout = 2s;
        if (!shares) {
            l.clientConnections = 0;
            l.clientRequestRate = 0;
            l.reserveConnections = 0;
        }
        startServer(l);
        // The render cloud is built before the attack: the test is about
        // the connections, not the build.
        for (int i = 0; i < 3000 && render(0).status != 200; ++i) std::this_thread::sleep_for(20ms);
        ASSERT_EQ(render(0).status, 200);
    }
    HttpReply render(int azimuth) { return get(kRender + std::to_string(azimuth)); }

    /// 300 half-sent requests from three addresses, and 256 idle
    /// WebSockets from four (half render sockets, half streams after hello).
    std::unique_ptr<Attack> attack() {
        auto a = std::make_unique<Attack>(port, 100ms);
        for (const char* source : {"127.0.0.2", "127.0.0.3", "127.0.0.4"}) a->halfSent(source, 100);
        for (const char* source : {"127.0.0.5", "127.0.0.6"})
            a->idleSockets(source, "/api/v1/volumes/blob/render/ws", false, 64);
        for (const char* source : {"127.0.0.7", "127.0.0.8"})
            a->idleSockets(source, "/api/v1/volumes/blob/stream", true, 64);
        a->start();
        std::this_thread::sleep_for(2s);  // every attacker has connected
        return a;
    }

    /// /healthz and a render in turn, each on a new connection, for `span`.
    Latencies measure(Clock::duration span) {
        Latencies l;
        const auto end = Clock::now() + span;
        for (int i = 1; Clock::now() < end; ++i) {
            const bool health = i % 2 == 0;
            const auto t0 = Clock::now();
            HttpReply r;
            try {
                r = health ? get("/healthz") : render(i);
            } catch (const std::exception& e) {
                r.body = e.what();
            }
            const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
            if (r.status == 200) {
                (health ? l.health : l.render).push_back(ms);
            } else if (l.failed++ == 0) {
                l.firstFailure = std::to_string(r.status) + " " + r.body;
            }
            std::this_thread::sleep_for(50ms);
        }
        return l;
    }
};

TEST_F(ConnectionFlood, WithoutTheSharesTheAttackHoldsEveryConnection) {
    startWith(false);
    const auto a = attack();
    const Latencies l = measure(4s);
    l.print("without the per-client shares");
    a->print();
    // The control: the attack is strong enough that it needs the shares.
    EXPECT_LT(l.answered(), l.failed) << "the attack did not starve the normal client";
}

TEST_F(ConnectionFlood, WithTheSharesTheNormalClientIsAnsweredWithinASecond) {
    startWith(true);
    const auto a = attack();
    const Latencies l = measure(6s);
    l.print("with the per-client shares");
    a->print();
    EXPECT_EQ(l.failed, 0) << l.firstFailure;
    EXPECT_GE(l.health.size(), 5u);
    EXPECT_GE(l.render.size(), 5u);
    EXPECT_LT(Latencies::max(l.health), 1000.0);
    EXPECT_LT(Latencies::max(l.render), 1000.0);
    EXPECT_GT(metric("mcvr_http_share_exceeded_total{share=\"client_connections\"}"), 0);
    EXPECT_LE(metric("mcvr_http_connections_open"), 7 * (32 + 2) + 1)
        << "seven attackers hold no more than their shares and the reserve";
}

}  // namespace
}  // namespace mcvr::test
