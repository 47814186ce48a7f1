#pragma once
// The server's structured log: one JSON object per line on standard error
// (or a sink given by a test), starting with an ISO 8601 UTC "time" and an
// "event": "request" lines carry remote, method, target, status, bytes and
// duration; "connection" lines say why a connection was closed by the
// server; others report jobs, the catalogue and start-up.

#include <functional>
#include <mutex>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace mcvr::server {

class ServerLog {
  public:
    using Sink = std::function<void(const std::string& line)>;

    /// Lines go to standard error.
    ServerLog();
    /// Lines go to `sink` (without the newline), one call at a time.
    explicit ServerLog(Sink sink);

    /// Writes {"time": ..., "event": event, ...fields}.
    void event(std::string_view event,
               const nlohmann::ordered_json& fields = nlohmann::ordered_json::object());

    void request(const std::string& remote, std::string_view method, std::string_view target,
                 int status, uint64_t bytes, double seconds);

  private:
    std::mutex mutex_;
    Sink sink_;
};

}  // namespace mcvr::server
