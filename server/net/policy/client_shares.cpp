#include "server/net/policy/client_shares.h"

#include <algorithm>

namespace mcvr::server {

// ---- Lease ------------------------------------------------------------------

ClientShares::Lease::Lease(Lease&& other) noexcept
    : shares_(std::exchange(other.shares_, nullptr)),
      client_(std::move(other.client_)),
      peer_(std::move(other.peer_)),
      kind_(other.kind_) {}

ClientShares::Lease& ClientShares::Lease::operator=(Lease&& other) noexcept {
    if (this != &other) {
        release();
        shares_ = std::exchange(other.shares_, nullptr);
        client_ = std::move(other.client_);
        peer_ = std::move(other.peer_);
        kind_ = other.kind_;
    }
    return *this;
}

ClientShares::Lease::~Lease() {
    release();
}

void ClientShares::Lease::release() {
    if (shares_) shares_->release(client_, kind_);
    shares_ = nullptr;
}

bool ClientShares::Lease::takeRequest(Clock::time_point now, double* wait) {
    return !shares_ || shares_->takeRequest(client_, now, wait);
}

bool ClientShares::Lease::follow(const std::optional<boost::asio::ip::address>& forwarded) {
    if (!shares_ || !shares_->trustProxy_ || kind_ != Kind::Full) return true;
    std::string client = forwarded ? clientOf(*forwarded) : peer_;
    if (client == client_) return true;
    if (!shares_->move(client_, client, forwarded.has_value())) return false;
    client_ = std::move(client);
    return true;
}

// ---- ClientShares ---------------------------------------------------------

std::string ClientShares::clientOf(const boost::asio::ip::address& address) {
    if (!address.is_v6() || address.to_v6().is_v4_mapped()) {
        const auto v4 = address.is_v6() ? boost::asio::ip::make_address_v4(
                                              boost::asio::ip::v4_mapped, address.to_v6())
                                        : address.to_v4();
        return v4.to_string();
    }
    auto bytes = address.to_v6().to_bytes();
    std::fill(bytes.begin() + 8, bytes.end(), 0);
    return boost::asio::ip::address_v6(bytes).to_string() + "/64";
}

void ClientShares::refill(Client& c, Clock::time_point now) const {
    const double elapsed = std::chrono::duration<double>(now - c.updated).count();
    if (elapsed > 0)
        c.tokens =
            std::min(limits_.clientRequestBurst, c.tokens + elapsed * limits_.clientRequestRate);
    c.updated = std::max(c.updated, now);
}

// A client may be forgotten once it holds no connection and its bucket is
// full again: remembering it longer would change nothing it is allowed.
bool ClientShares::forgettable(Client& c, Clock::time_point now) const {
    if (c.full > 0 || c.reserve > 0) return false;
    refill(c, now);
    return c.tokens >= limits_.clientRequestBurst;
}

void ClientShares::sweep(Clock::time_point now) {
    if (clients_.size() < sweepAt_) return;
    for (auto it = clients_.begin(); it != clients_.end();)
        it = forgettable(it->second, now) ? clients_.erase(it) : std::next(it);
    sweepAt_ = std::max<size_t>(1024, 2 * clients_.size());
}

// A client met for the first time starts with a full bucket.
ClientShares::ClientMap::iterator ClientShares::entry(const std::string& key,
                                                      Clock::time_point now) {
    auto [it, fresh] = clients_.try_emplace(key);
    if (fresh) {
        it->second.tokens = limits_.clientRequestBurst;
        it->second.updated = now;
    }
    return it;
}

std::optional<ClientShares::Lease> ClientShares::admit(const boost::asio::ip::address& address,
                                                       Clock::time_point now) {
    const std::string key = clientOf(address);
    std::lock_guard lock(mutex_);
    sweep(now);
    const auto it = entry(key, now);
    Client& c = it->second;
    const bool serverFull = fullOpen_ >= limits_.maxConnections;
    // Behind a trusted proxy the peer is the proxy: the shares are its
    // clients', counted once a request names them (Lease::follow).
    const bool clientFull =
        !trustProxy_ && limits_.clientConnections > 0 && c.full >= limits_.clientConnections;
    if (!serverFull && !clientFull) {
        ++c.full;
        ++fullOpen_;
        tracked();
        return Lease(this, key, Kind::Full);
    }
    ++(serverFull ? metrics_.overServerConnections : metrics_.overClientConnections);
    if (reserveOpen_ < limits_.reserveConnections && c.reserve < limits_.reservePerClient) {
        ++c.reserve;
        ++reserveOpen_;
        ++metrics_.reserveOpen;
        tracked();
        return Lease(this, key, Kind::ExemptOnly);
    }
    if (forgettable(c, now)) clients_.erase(it);
    tracked();
    return std::nullopt;
}

void ClientShares::release(const std::string& client, Kind kind) {
    std::lock_guard lock(mutex_);
    auto it = clients_.find(client);
    if (it == clients_.end()) return;
    Client& c = it->second;
    if (kind == Kind::Full) {
        --c.full;
        --fullOpen_;
    } else {
        --c.reserve;
        --reserveOpen_;
        --metrics_.reserveOpen;
    }
    if (forgettable(c, Clock::now())) clients_.erase(it);
    tracked();
}

bool ClientShares::move(const std::string& from, const std::string& to, bool limited) {
    const auto now = Clock::now();
    std::lock_guard lock(mutex_);
    sweep(now);
    const auto it = entry(to, now);
    Client& c = it->second;
    if (limited && limits_.clientConnections > 0 && c.full >= limits_.clientConnections) {
        ++metrics_.overClientConnections;
        if (forgettable(c, now)) clients_.erase(it);
        tracked();
        return false;
    }
    ++c.full;
    if (auto old = clients_.find(from); old != clients_.end()) {
        --old->second.full;
        if (forgettable(old->second, now)) clients_.erase(old);
    }
    tracked();
    return true;
}

void ClientShares::tracked() {
    metrics_.clientsTracked = int64_t(clients_.size());
}

bool ClientShares::takeRequest(const std::string& client, Clock::time_point now, double* wait) {
    if (limits_.clientRequestRate <= 0) return true;
    std::lock_guard lock(mutex_);
    auto it = clients_.find(client);
    if (it == clients_.end()) return true;  // a lease always has its client
    Client& c = it->second;
    refill(c, now);
    if (c.tokens >= 1.0) {
        c.tokens -= 1.0;
        return true;
    }
    ++metrics_.overClientRequests;
    if (wait) *wait = (1.0 - c.tokens) / limits_.clientRequestRate;
    return false;
}

int ClientShares::fullOpen() const {
    std::lock_guard lock(mutex_);
    return fullOpen_;
}

size_t ClientShares::clients() const {
    std::lock_guard lock(mutex_);
    return clients_.size();
}

}  // namespace mcvr::server
