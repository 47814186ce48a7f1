#pragma once
// Each client's share of the transport, as nginx's limit_conn and limit_req
// give it by address: how many connections one client may hold open, and
// how many requests it may make a second (a token bucket with a burst).
// Beyond a client's share, or once the server's connection limit is
// reached, a small reserve of connections remains that may ask only the
// exempt routes (/healthz, /metrics): a client that holds its share, or
// many that hold the whole limit, cannot keep a health check from being
// answered. A client is its remote address; an IPv6 address counts by its
// /64 prefix, what one host is usually given. Behind a trusted proxy
// (--trust-proxy), every peer is the proxy, whose connections only the
// server's limit bounds, and a request's client is the address the proxy
// reports (forwarded.h) or, without a readable one, the peer: its
// connection counts toward that client's share from the request on, and
// the request spends that client's tokens.

#include <chrono>
#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <string>

#include <boost/asio/ip/address.hpp>

#include "server/net/http_limits.h"
#include "server/net/http_metrics.h"

namespace mcvr::server {

class ClientShares {
  public:
    using Clock = std::chrono::steady_clock;

    /// What a connection was admitted to.
    enum class Kind {
        Full,        ///< within the client's share and the server's limit
        ExemptOnly,  ///< in the reserve: one request, and only for an exempt route
    };

    /// A connection's place under the limits, given back when it is
    /// destroyed. An empty lease (a session made without shares) is Full
    /// and never limited.
    class Lease {
      public:
        Lease() = default;
        Lease(Lease&& other) noexcept;
        Lease& operator=(Lease&& other) noexcept;
        Lease(const Lease&) = delete;
        Lease& operator=(const Lease&) = delete;
        ~Lease();

        Kind kind() const { return kind_; }
        const std::string& client() const { return client_; }
        /// Takes one of the client's request tokens at `now`. False when
        /// none is left; `*wait` is then the seconds until there is one.
        bool takeRequest(Clock::time_point now, double* wait);
        /// Counts the connection toward the share of the client the proxy
        /// reports for its current request (`forwarded`), or of its peer
        /// without one. False, and counted as before, when that client's
        /// connections are all taken. Only a Full lease of shares that
        /// trust a proxy moves; any other stays with its peer.
        bool follow(const std::optional<boost::asio::ip::address>& forwarded);

      private:
        friend class ClientShares;
        Lease(ClientShares* shares, std::string client, Kind kind)
            : shares_(shares), client_(client), peer_(std::move(client)), kind_(kind) {}
        void release();

        ClientShares* shares_ = nullptr;
        std::string client_;  ///< whom the connection counts for now
        std::string peer_;    ///< the connection's own address
        Kind kind_ = Kind::Full;
    };

    /// Counts what the shares refuse in `metrics` (the share_exceeded
    /// counters, the reserve and client gauges). With `trustProxy`, a
    /// request's client is the one its proxy reports (Lease::follow).
    ClientShares(const HttpLimits& limits, HttpMetrics& metrics, bool trustProxy = false)
        : limits_(limits), metrics_(metrics), trustProxy_(trustProxy) {}
    ClientShares(const ClientShares&) = delete;
    ClientShares& operator=(const ClientShares&) = delete;

    /// A place for a new connection from `address`: Full within the
    /// client's share and the server's limit, else ExemptOnly while the
    /// reserve has room (for the server and for this client), else none.
    std::optional<Lease> admit(const boost::asio::ip::address& address, Clock::time_point now);

    /// The client an address counts as: the address, or an IPv6 one's /64.
    static std::string clientOf(const boost::asio::ip::address& address);

    bool trustsProxy() const { return trustProxy_; }
    int fullOpen() const;    ///< connections admitted Full and open now
    size_t clients() const;  ///< clients remembered (open connections or a bucket refilling)

  private:
    struct Client {
        int full = 0, reserve = 0;  ///< open connections
        double tokens = 0.0;        ///< request tokens, at most the burst
        Clock::time_point updated;  ///< when `tokens` was last brought up to date
    };

    using ClientMap = std::map<std::string, Client>;

    ClientMap::iterator entry(const std::string& key, Clock::time_point now);
    void refill(Client& c, Clock::time_point now) const;
    bool forgettable(Client& c, Clock::time_point now) const;
    void sweep(Clock::time_point now);
    void release(const std::string& client, Kind kind);
    /// Moves one Full connection from client `from` to `to`, within `to`'s
    /// share when `limited`.
    bool move(const std::string& from, const std::string& to, bool limited);
    bool takeRequest(const std::string& client, Clock::time_point now, double* wait);

    void tracked();

    const HttpLimits& limits_;
    HttpMetrics& metrics_;
    const bool trustProxy_;
    mutable std::mutex mutex_;
    ClientMap clients_;
    size_t sweepAt_ = 1024;  ///< the table size at which forgettable clients are dropped
    int fullOpen_ = 0, reserveOpen_ = 0;
};

}  // namespace mcvr::server
