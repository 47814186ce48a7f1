#include "server/net/policy/cors_policy.h"

#include <algorithm>

#include <boost/beast/core/string.hpp>

#include "core/util/error.h"
#include "core/util/split_text.h"
#include "server/net/json_error.h"
#include "server/net/policy/host_policy.h"

namespace mcvr::server {
namespace {

// What a page may send: the token, the format it wants, and its cached
// copy's tag; and how long a browser may keep the preflight's answer.
constexpr const char* kAllowHeaders = "Authorization, Accept, If-None-Match";
constexpr const char* kAllowMethods = "GET, HEAD";
constexpr const char* kMaxAgeSeconds = "600";

EmptyResponse noContent(const Request& request) {
    EmptyResponse res{beast_http::status::no_content, request.version()};
    res.set(beast_http::field::server, "mcvr-server");
    res.keep_alive(request.keep_alive());
    return res;
}

bool simpleMethod(std::string_view method) {
    return method == "GET" || method == "HEAD";
}

}  // namespace

CorsPolicy::CorsPolicy(std::vector<std::string> origins) {
    for (const std::string& origin : origins) {
        if (origin == "*") {
            any_ = true;
            continue;
        }
        const auto page = webOrigin(origin);
        if (!page)
            throw ArgumentError("--cors-origin " + origin +
                                ": expected http[s]://host[:port], a web page's origin, or * "
                                "for every site (unguarded volumes only)");
        origins_.push_back(*page);
    }
}

bool CorsPolicy::anyOriginFor(const Rule& rule) const {
    if (rule.audience == Audience::Guarded) return false;
    return any_ || (origins_.empty() && rule.fallback == Fallback::AnyOrigin);
}

std::string CorsPolicy::allowedOrigin(std::string_view origin, const Rule& rule) const {
    if (anyOriginFor(rule)) return "*";
    if (origin.empty()) return "";
    const auto page = webOrigin(origin);
    if (page && std::find(origins_.begin(), origins_.end(), *page) != origins_.end())
        return std::string(origin);
    return "";
}

beast_http::fields CorsPolicy::headers(std::string_view origin, const Rule& rule) const {
    beast_http::fields f;
    const std::string allowed = allowedOrigin(origin, rule);
    if (!allowed.empty()) {
        f.set(beast_http::field::access_control_allow_origin, allowed);
        if (!rule.exposeHeaders.empty())
            f.set(beast_http::field::access_control_expose_headers, rule.exposeHeaders);
    }
    if (!anyOriginFor(rule) && !origins_.empty()) f.set(beast_http::field::vary, "Origin");
    return f;
}

CorsPolicy::Audience CorsPolicy::preflightAudience(const Request& request) {
    for (const std::string& name :
         splitText(request[beast_http::field::access_control_request_headers], ","))
        if (boost::beast::iequals(trimWhitespace(name), "authorization")) return Audience::Guarded;
    return Audience::Public;
}

Response CorsPolicy::preflight(const Request& request, const Rule& rule) const {
    const std::string_view origin = request[beast_http::field::origin];
    if (origin.empty()) {
        EmptyResponse res = noContent(request);
        res.set(beast_http::field::allow, kAllow);
        return res;
    }
    const std::string_view method = request[beast_http::field::access_control_request_method];
    if (!method.empty() && !simpleMethod(method)) {
        StringResponse res = errorResponse(
            ApiError::MethodNotAllowed,
            "a page may ask for this resource with GET or HEAD only, not " + std::string(method),
            request.version(), request.keep_alive());
        res.set(beast_http::field::allow, kAllow);
        return res;
    }
    if (allowedOrigin(origin, rule).empty()) {
        const bool guardedOnly = rule.audience == Audience::Guarded && any_;
        return errorResponse(
            ApiError::ForbiddenOrigin,
            "pages of " + std::string(webOrigin(origin).value_or("that origin")) +
                " may not read this resource" +
                (guardedOnly ? " with a bearer token: '--cors-origin *' shares only answers "
                               "to requests without one; name the site with --cors-origin ORIGIN"
                             : ": start the server with --cors-origin ORIGIN to allow that site"),
            request.version(), request.keep_alive());
    }
    EmptyResponse res = noContent(request);
    for (const auto& field : headers(origin, rule)) res.set(field.name_string(), field.value());
    res.set(beast_http::field::access_control_allow_methods, kAllowMethods);
    res.set(beast_http::field::access_control_allow_headers, kAllowHeaders);
    res.set(beast_http::field::access_control_max_age, kMaxAgeSeconds);
    return res;
}

}  // namespace mcvr::server
