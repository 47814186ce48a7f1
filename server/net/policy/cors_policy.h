#pragma once
// Which pages of other sites may read a route's answers (CORS, --cors-origin),
// and the headers that tell a browser so. A route's answer is public (an
// unguarded volume's image) or guarded (it needs a bearer token). `*` shares
// public answers with every origin; a guarded answer is shared only with an
// origin named in full, with that origin in Access-Control-Allow-Origin and
// `Vary: Origin`, so that a cache never hands it to a page of another site.
// Routes whose public answers are meant for every site (IIIF) ask for `*` as
// their fallback when no origin is configured. This governs only what a
// page's script may read; which pages may open WebSockets is HostPolicy's.

#include <string>
#include <string_view>
#include <vector>

#include "server/net/http_message.h"

namespace mcvr::server {

class CorsPolicy {
  public:
    enum class Audience { Public, Guarded };
    /// What a route offers when no --cors-origin is given.
    enum class Fallback { None, AnyOrigin };
    /// How one request's answer may be shared.
    struct Rule {
        Audience audience = Audience::Public;
        Fallback fallback = Fallback::None;
        std::string_view exposeHeaders;  ///< response headers a page's script may read
    };

    /// `origins` are "http[s]://host[:port]" or "*". Throws ArgumentError
    /// naming --cors-origin for any other form.
    explicit CorsPolicy(std::vector<std::string> origins = {});

    /// The headers of an answer to a request from `origin` (empty when the
    /// request has none): Access-Control-Allow-Origin and -Expose-Headers
    /// when the origin may read it, and `Vary: Origin` whenever the answer
    /// depends on the origin.
    beast_http::fields headers(std::string_view origin, const Rule& rule) const;

    /// The audience of a preflight: guarded when the request it asks for
    /// would carry Authorization (a bearer token), public otherwise. A
    /// preflight carries no token, so a route's own audience (which volume,
    /// whether the token opens it) cannot be known; this one depends on the
    /// request alone, so that no preflight's answer tells which names are
    /// guarded.
    static Audience preflightAudience(const Request& request);

    /// The answer to an OPTIONS request: for a preflight from an origin
    /// that may read the route, 204 with the headers above and the methods,
    /// request headers and lifetime it allows; from any other origin 403
    /// forbidden_origin without a CORS header; a preflight for a method
    /// other than GET or HEAD 405; an OPTIONS without Origin (not a
    /// browser) 204 with Allow.
    Response preflight(const Request& request, const Rule& rule) const;

    /// The methods a route with a CORS rule answers.
    static constexpr const char* kAllow = "GET, HEAD, OPTIONS";

  private:
    /// "*", the origin itself, or "" when `origin` may not read the answer.
    std::string allowedOrigin(std::string_view origin, const Rule& rule) const;
    bool anyOriginFor(const Rule& rule) const;

    std::vector<std::string> origins_;  ///< named in full, normalized
    bool any_ = false;                  ///< "*" was given
};

}  // namespace mcvr::server
