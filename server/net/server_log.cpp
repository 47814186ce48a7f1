#include "server/net/server_log.h"

#include <chrono>
#include <cstdio>
#include <ctime>

namespace mcvr::server {
namespace {

std::string utcNow() {
    const auto now = std::chrono::system_clock::now();
    const auto ms =
        std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() %
        1000;
    const std::time_t t = std::chrono::system_clock::to_time_t(now);
    std::tm tm{};
    gmtime_r(&t, &tm);
    char text[64];
    std::snprintf(text, sizeof text, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900,
                  tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, int(ms));
    return text;
}

}  // namespace

ServerLog::ServerLog()
    : sink_([](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); }) {}

ServerLog::ServerLog(Sink sink) : sink_(std::move(sink)) {}

void ServerLog::event(std::string_view event, const nlohmann::ordered_json& fields) {
    nlohmann::ordered_json line = {{"time", utcNow()}, {"event", event}};
    for (const auto& [key, value] : fields.items()) line[key] = value;
    // Targets and names come from clients: invalid UTF-8 is replaced, not thrown on.
    const std::string text = line.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    std::lock_guard lock(mutex_);
    sink_(text);
}

void ServerLog::request(const std::string& remote, std::string_view method, std::string_view target,
                        int status, uint64_t bytes, double seconds) {
    // A few hundred bytes of target are enough to tell requests apart.
    const std::string shownTarget(target.substr(0, 512));
    event("request", {{"remote", remote},
                      {"method", method},
                      {"target", shownTarget},
                      {"status", status},
                      {"bytes", bytes},
                      {"ms", double(int64_t(seconds * 1e6)) / 1e3}});
}

}  // namespace mcvr::server
