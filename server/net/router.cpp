#include "server/net/router.h"

#include <optional>
#include <stdexcept>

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

// The CORS headers of a route's answer, added to those it set itself (a
// Vary of its own keeps its names).
void addCrossOrigin(Response& response, const beast_http::fields& headers) {
    std::visit(
        [&](auto& r) {
            for (const auto& field : headers) {
                const auto own = r.find(field.name());
                if (field.name() == beast_http::field::vary && own != r.end())
                    r.set(field.name(),
                          std::string(own->value()) + ", " + std::string(field.value()));
                else
                    r.set(field.name_string(), field.value());
            }
        },
        response);
}

// The deferred work's response, finished as dispatch() finishes the others.
Deferred finishing(Deferred work, const Request& request, beast_http::fields crossOrigin) {
    const bool head = request.method() == beast_http::verb::head;
    const unsigned version = request.version();
    const bool keepAlive = request.keep_alive();
    return [work = std::move(work), head, version, keepAlive,
            crossOrigin = std::move(crossOrigin)](Responder done) {
        work([done = std::move(done), head, version, keepAlive, crossOrigin](Response&& response) {
            if (head) response = headOnly(std::move(response));
            addCrossOrigin(response, crossOrigin);
            setConnection(response, version, keepAlive);
            done(std::move(response));
        });
    };
}

}  // namespace

void Router::get(const std::string& pattern, RouteHandler handler, ShareRule shares) {
    routes_.push_back({pattern, split(pattern), std::move(handler), {}, {}, shares, {}});
}

void Router::getStream(const std::string& pattern, StreamRoute route) {
    routes_.push_back({pattern, split(pattern), {}, std::move(route), {}, ShareRule::Counted, {}});
}

void Router::getDeferred(const std::string& pattern, DeferredHandler handler) {
    routes_.push_back(
        {pattern, split(pattern), {}, {}, std::move(handler), ShareRule::Counted, {}});
}

void Router::shareCrossOrigin(const std::string& pattern, CrossOriginRoute rule) {
    for (Route& r : routes_)
        if (r.pattern == pattern) {
            r.cors = std::move(rule);
            return;
        }
    throw std::logic_error("shareCrossOrigin: no route " + pattern);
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
        r.set(beast_http::field::allow, route.cors ? CorsPolicy::kAllow : "GET, HEAD");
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
    beast_http::fields crossOrigin;
    try {
        const RequestTarget target = parseTarget(request.target());
        const Route* found = route(target);
        if (!found)
            throw HttpError(ApiError::NotFound,
                            "no such resource: " + std::string(targetPath(request.target())));
        result.route = found->pattern;
        RouteRequest routed{request, target, *match(found->segments, target.segments), secure, {}};
        if (found->cors) {
            const CrossOriginRoute& cors = *found->cors;
            // A preflight is answered here: it runs no handler and carries
            // only the preflight's own headers. It carries no token either,
            // so its audience is what the page means to send, never the name.
            if (request.method() == beast_http::verb::options) {
                const CorsPolicy::Rule rule{CorsPolicy::preflightAudience(request), cors.fallback,
                                            cors.exposeHeaders};
                result.response = cors.policy->preflight(request, rule);
                setConnection(result.response, request.version(), request.keep_alive());
                return result;
            }
            const CorsPolicy::Rule rule{cors.audience(routed), cors.fallback, cors.exposeHeaders};
            crossOrigin = routed.crossOrigin =
                cors.policy->headers(request[beast_http::field::origin], rule);
        }
        result.response = call(*found, routed, &result.takeover, &result.deferred);
        if (result.deferred)
            result.deferred = finishing(std::move(result.deferred), request, crossOrigin);
    } catch (...) {
        result.response = errorResponseOf(std::current_exception());
    }
    if (request.method() == beast_http::verb::head)
        result.response = headOnly(std::move(result.response));
    addCrossOrigin(result.response, crossOrigin);
    setConnection(result.response, request.version(), request.keep_alive());
    return result;
}

}  // namespace mcvr::server
