#include "server/net/router.h"

#include <optional>

#include <boost/beast/websocket/rfc6455.hpp>

#include "server/net/json_error.h"
#include "server/net/websocket_key.h"

namespace mcvr::server {
namespace {

std::vector<std::string> split(const std::string& pattern) {
    std::vector<std::string> parts;
    size_t begin = 1;
    while (begin <= pattern.size()) {
        size_t end = pattern.find('/', begin);
        if (end == std::string::npos) end = pattern.size();
        parts.push_back(pattern.substr(begin, end - begin));
        begin = end + 1;
    }
    if (pattern == "/") parts.clear();
    return parts;
}

bool isPlaceholder(const std::string& s) {
    return s.size() > 2 && s.front() == '{';
}

std::optional<std::vector<std::string>> match(const std::vector<std::string>& pattern,
                                              const std::vector<std::string>& path) {
    if (pattern.size() != path.size()) return std::nullopt;
    std::vector<std::string> params;
    for (size_t i = 0; i < path.size(); ++i) {
        if (isPlaceholder(pattern[i]))
            params.push_back(path[i]);
        else if (pattern[i] != path[i])
            return std::nullopt;
    }
    return params;
}

void setConnection(Response& response, unsigned version, bool keepAlive) {
    std::visit(
        [&](auto& r) {
            r.version(version);
            r.keep_alive(keepAlive);
        },
        response);
}

// The deferred work's response, finished as dispatch() finishes the others.
Deferred finishing(Deferred work, const Request& request) {
    const bool head = request.method() == beast_http::verb::head;
    const unsigned version = request.version();
    const bool keepAlive = request.keep_alive();
    return [work = std::move(work), head, version, keepAlive](Responder done) {
        work([done = std::move(done), head, version, keepAlive](Response&& response) {
            if (head) response = headOnly(std::move(response));
            setConnection(response, version, keepAlive);
            done(std::move(response));
        });
    };
}

}  // namespace

void Router::get(const std::string& pattern, RouteHandler handler, ShareRule shares) {
    routes_.push_back({pattern, split(pattern), std::move(handler), {}, {}, shares});
}

void Router::getStream(const std::string& pattern, StreamRoute route) {
    routes_.push_back({pattern, split(pattern), {}, std::move(route), {}, ShareRule::Counted});
}

void Router::getDeferred(const std::string& pattern, DeferredHandler handler) {
    routes_.push_back({pattern, split(pattern), {}, {}, std::move(handler), ShareRule::Counted});
}

Response Router::call(const Route& route, const RouteRequest& routed, Takeover* takeover,
                      Deferred* deferred) const {
    const Request& request = routed.request;
    const auto method = request.method();
    if (method != beast_http::verb::get && method != beast_http::verb::head) {
        StringResponse r =
            errorResponse(ApiError::MethodNotAllowed,
                          "method " + std::string(request.method_string()) + " is not allowed on " +
                              route.pattern + ": use GET or HEAD");
        r.set(beast_http::field::allow, "GET, HEAD");
        return r;
    }
    if (route.handler) return route.handler(routed);
    if (route.deferred) {
        auto answer = route.deferred(routed);
        if (auto* now = std::get_if<Response>(&answer)) return std::move(*now);
        *deferred = std::move(std::get<Deferred>(answer));
        return EmptyResponse{beast_http::status::ok, request.version()};  // not written
    }
    auto answer = route.stream.start(routed);
    if (auto* refused = std::get_if<Response>(&answer)) return std::move(*refused);
    if (boost::beast::websocket::is_upgrade(request)) checkWebSocketKey(request);
    if (method == beast_http::verb::get) *takeover = std::move(std::get<Takeover>(answer));
    // A HEAD learns what the stream would be without starting it.
    EmptyResponse head{beast_http::status::ok, request.version()};
    head.set(beast_http::field::content_type, route.stream.headContentType);
    return head;
}

const Router::Route* Router::route(const RequestTarget& target) const {
    for (const Route& r : routes_)
        if (match(r.segments, target.segments)) return &r;
    return nullptr;
}

Router::Match Router::find(std::string_view target) const {
    try {
        if (const Route* r = route(parseTarget(target))) return {r->pattern, r->shares};
    } catch (const std::exception&) {
        // A target that cannot be decoded matches no route.
    }
    return {"unmatched", ShareRule::Counted};
}

Router::Result Router::dispatch(const Request& request, bool secure) const {
    Result result{errorResponse(ApiError::Internal, ""), "unmatched", {}, {}};
    try {
        const RequestTarget target = parseTarget(request.target());
        const Route* found = route(target);
        if (!found)
            throw HttpError(ApiError::NotFound,
                            "no such resource: " + std::string(targetPath(request.target())));
        result.route = found->pattern;
        const RouteRequest routed{request, target, *match(found->segments, target.segments),
                                  secure};
        result.response = call(*found, routed, &result.takeover, &result.deferred);
        if (result.deferred) result.deferred = finishing(std::move(result.deferred), request);
    } catch (...) {
        result.response = errorResponseOf(std::current_exception());
    }
    if (request.method() == beast_http::verb::head)
        result.response = headOnly(std::move(result.response));
    setConnection(result.response, request.version(), request.keep_alive());
    return result;
}

}  // namespace mcvr::server
