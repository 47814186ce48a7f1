#pragma once
// A TCP proxy on loopback that behaves like a slow link: each direction is a
// token bucket of the given rate (bytes leave one after another at that
// rate) followed by a fixed one-way latency, with at most a bounded number of
// bytes in flight, so that a sender sees the backpressure a real bottleneck
// gives. Benchmarks put it between a client and the server to measure how
// the stream adapts to bandwidth; it is a measuring tool, not part of the
// product. One thread pair per connection and direction: few connections.

#include <boost/asio/ip/tcp.hpp>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace mcvr::bench {

struct LinkShape {
    double bitsPerSecond = 10e6;                ///< each direction
    std::chrono::microseconds latency{10'000};  ///< one way
    size_t maxInFlightBytes = size_t(1) << 20;  ///< queued inside the link, each direction
};

class ThrottleProxy {
  public:
    /// Listens on 127.0.0.1 (port 0: any free port) and forwards every
    /// connection to 127.0.0.1:upstreamPort through a link of `shape`.
    ThrottleProxy(uint16_t upstreamPort, LinkShape shape, uint16_t port = 0);
    ~ThrottleProxy();
    ThrottleProxy(const ThrottleProxy&) = delete;
    ThrottleProxy& operator=(const ThrottleProxy&) = delete;

    uint16_t port() const { return port_; }
    /// Bytes delivered toward the client, over all connections so far.
    uint64_t bytesDown() const { return bytesDown_; }

  private:
    class Pipe;
    void acceptLoop();

    uint16_t upstreamPort_;
    LinkShape shape_;
    boost::asio::io_context io_;
    boost::asio::ip::tcp::acceptor acceptor_;
    uint16_t port_ = 0;
    std::atomic<bool> stopping_{false};
    std::atomic<uint64_t> bytesDown_{0};
    std::mutex mutex_;
    std::vector<std::shared_ptr<Pipe>> pipes_;
    std::thread acceptor_thread_;
};

}  // namespace mcvr::bench
