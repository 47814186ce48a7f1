#include "server/http/router.h"

#include <optional>

#include "server/http/json_error.h"

namespace mcvr::http {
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

void setConnection(Response& response, const Request& request) {
    std::visit(
        [&](auto& r) {
            r.version(request.version());
            r.keep_alive(request.keep_alive());
        },
        response);
}

}  // namespace

void Router::get(const std::string& pattern, RouteHandler handler) {
    routes_.push_back({pattern, split(pattern), std::move(handler), {}});
}

void Router::getStream(const std::string& pattern, StreamRoute route) {
    routes_.push_back({pattern, split(pattern), {}, std::move(route)});
}

Response Router::call(const Route& route, const Request& request, const RequestTarget& target,
                      Takeover* takeover) const {
    const auto method = request.method();
    if (method != beast_http::verb::get && method != beast_http::verb::head) {
        StringResponse r =
            errorResponse(beast_http::status::method_not_allowed, "method_not_allowed",
                          "method " + std::string(request.method_string()) + " is not allowed on " +
                              route.pattern + ": use GET or HEAD");
        r.set(beast_http::field::allow, "GET, HEAD");
        return r;
    }
    RouteRequest routed{request, target, *match(route.segments, target.segments)};
    if (route.handler) return route.handler(routed);
    auto answer = route.stream.start(routed);
    if (auto* refused = std::get_if<Response>(&answer)) return std::move(*refused);
    if (method == beast_http::verb::get) *takeover = std::move(std::get<Takeover>(answer));
    // A HEAD learns what the stream would be without starting it.
    EmptyResponse head{beast_http::status::ok, request.version()};
    head.set(beast_http::field::content_type, route.stream.headContentType);
    return head;
}

Router::Result Router::dispatch(const Request& request) const {
    Result result{errorResponse(beast_http::status::internal_server_error, "internal", ""),
                  "unmatched", {}};
    try {
        const RequestTarget target = parseTarget(request.target());
        const Route* found = nullptr;
        for (const Route& r : routes_)
            if (!found && match(r.segments, target.segments)) found = &r;
        if (!found)
            throw HttpError(beast_http::status::not_found, "not_found",
                            "no such resource: " + std::string(targetPath(request.target())));
        result.route = found->pattern;
        result.response = call(*found, request, target, &result.takeover);
    } catch (const HttpError& e) {
        result.response = errorResponse(e);
    } catch (const ArgumentError& e) {
        result.response = errorResponse(beast_http::status::bad_request, "bad_parameter", e.what());
    } catch (const std::exception& e) {
        result.response = errorResponse(beast_http::status::internal_server_error, "internal",
                                        std::string("internal error: ") + e.what());
    }
    if (request.method() == beast_http::verb::head)
        result.response = headOnly(std::move(result.response));
    setConnection(result.response, request);
    return result;
}

}  // namespace mcvr::http
