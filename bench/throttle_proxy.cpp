#include "bench/throttle_proxy.h"

#include <boost/asio/connect.hpp>
#include <boost/asio/write.hpp>

#include <condition_variable>
#include <deque>

namespace mcvr::bench {

namespace net = boost::asio;
using tcp = net::ip::tcp;
using Clock = std::chrono::steady_clock;

namespace {

/// Both ends of one proxied connection.
struct Connection {
    explicit Connection(net::io_context& io) : client(io), upstream(io) {}
    tcp::socket client, upstream;

    void close() {
        boost::system::error_code ec;
        client.shutdown(tcp::socket::shutdown_both, ec);
        upstream.shutdown(tcp::socket::shutdown_both, ec);
    }
};

}  // namespace

/// One direction of a connection: a reader that stamps each read with the
/// time its last byte leaves the bottleneck plus the latency, and a writer
/// that delivers it then.
class ThrottleProxy::Pipe {
  public:
    Pipe(std::shared_ptr<Connection> c, bool down, const LinkShape& shape,
         std::atomic<uint64_t>* delivered)
        : c_(std::move(c)), down_(down), shape_(shape), delivered_(delivered) {
        reader_ = std::thread([this] { read(); });
        writer_ = std::thread([this] { write(); });
    }
    ~Pipe() {
        c_->close();
        {
            std::lock_guard lock(mutex_);
            ended_ = true;
        }
        changed_.notify_all();
        reader_.join();
        writer_.join();
    }

  private:
    struct Piece {
        std::vector<char> bytes;
        Clock::time_point release;
    };

    tcp::socket& from() { return down_ ? c_->upstream : c_->client; }
    tcp::socket& to() { return down_ ? c_->client : c_->upstream; }

    void read() {
        Clock::time_point departure = Clock::now();
        std::vector<char> buffer(16384);
        for (;;) {
            boost::system::error_code ec;
            const size_t n = from().read_some(net::buffer(buffer), ec);
            if (ec || n == 0) break;
            const auto now = Clock::now();
            const auto serialize = std::chrono::duration_cast<Clock::duration>(
                std::chrono::duration<double>(8.0 * double(n) / shape_.bitsPerSecond));
            departure = std::max(departure, now) + serialize;
            std::unique_lock lock(mutex_);
            changed_.wait(lock, [&] { return ended_ || queued_ < shape_.maxInFlightBytes; });
            if (ended_) return;
            queue_.push_back(
                {{buffer.begin(), buffer.begin() + long(n)}, departure + shape_.latency});
            queued_ += n;
            changed_.notify_all();
        }
        std::lock_guard lock(mutex_);
        inputDone_ = true;
        changed_.notify_all();
    }

    void write() {
        for (;;) {
            Piece piece;
            {
                std::unique_lock lock(mutex_);
                changed_.wait(lock, [&] { return ended_ || inputDone_ || !queue_.empty(); });
                if (ended_ || queue_.empty()) break;
                piece = std::move(queue_.front());
                queue_.pop_front();
            }
            std::this_thread::sleep_until(piece.release);
            if (down_) *delivered_ += piece.bytes.size();  // out of the link, to the receiver
            boost::system::error_code ec;
            net::write(to(), net::buffer(piece.bytes), ec);
            if (ec) {
                c_->close();
                break;
            }
            std::lock_guard lock(mutex_);
            queued_ -= piece.bytes.size();
            changed_.notify_all();
        }
        // The other side learns that this direction ended, as over a real link.
        boost::system::error_code ec;
        to().shutdown(tcp::socket::shutdown_send, ec);
    }

    std::shared_ptr<Connection> c_;
    bool down_;
    LinkShape shape_;
    std::atomic<uint64_t>* delivered_;
    std::mutex mutex_;
    std::condition_variable changed_;
    std::deque<Piece> queue_;
    size_t queued_ = 0;
    bool inputDone_ = false, ended_ = false;
    std::thread reader_, writer_;
};

ThrottleProxy::ThrottleProxy(uint16_t upstreamPort, LinkShape shape, uint16_t port)
    : upstreamPort_(upstreamPort), shape_(shape), acceptor_(io_) {
    const tcp::endpoint at(net::ip::make_address("127.0.0.1"), port);
    acceptor_.open(at.protocol());
    acceptor_.set_option(tcp::acceptor::reuse_address(true));
    acceptor_.bind(at);
    acceptor_.listen();
    port_ = acceptor_.local_endpoint().port();
    acceptor_thread_ = std::thread([this] { acceptLoop(); });
}

ThrottleProxy::~ThrottleProxy() {
    stopping_ = true;
    boost::system::error_code ec;
    // Wakes the blocked accept with a connection of our own.
    tcp::socket poke(io_);
    poke.connect({net::ip::make_address("127.0.0.1"), port_}, ec);
    acceptor_thread_.join();
    std::lock_guard lock(mutex_);
    pipes_.clear();
}

void ThrottleProxy::acceptLoop() {
    while (!stopping_) {
        auto c = std::make_shared<Connection>(io_);
        boost::system::error_code ec;
        acceptor_.accept(c->client, ec);
        if (ec || stopping_) break;
        c->upstream.connect({net::ip::make_address("127.0.0.1"), upstreamPort_}, ec);
        if (ec) {
            c->close();
            continue;
        }
        c->client.set_option(tcp::no_delay(true), ec);
        c->upstream.set_option(tcp::no_delay(true), ec);
        std::lock_guard lock(mutex_);
        pipes_.push_back(std::make_shared<Pipe>(c, false, shape_, &bytesDown_));
        pipes_.push_back(std::make_shared<Pipe>(c, true, shape_, &bytesDown_));
    }
}

}  // namespace mcvr::bench
