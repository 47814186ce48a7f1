#pragma once
// The route table: path patterns ("/api/v1/volumes/{name}") mapped to plain
// functions from a request to a response. dispatch() never throws: a bad
// target is a 400, an unknown path a 404, a method other than GET or HEAD a
// 405, and an exception from a handler its JSON error (HttpError) or a 500.
// A route that shares its answers with pages of other sites (CORS) also
// answers OPTIONS preflights, and every answer it makes, errors included,
// carries the CORS headers its request earns.

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "server/net/connection_stream.h"
#include "server/net/http_message.h"
#include "server/net/policy/client_shares.h"
#include "server/net/policy/cors_policy.h"
#include "server/net/request_target.h"

namespace mcvr::server {

/// What a handler is given: the request, its decoded target, the values
/// of the pattern's {placeholders} in order, and whether it came over TLS
/// (HTTPS or WSS), for the URLs an answer names.
struct RouteRequest {
    const Request& request;
    const RequestTarget& target;
    std::vector<std::string> params;
    bool secure = false;  ///< whether the connection is encrypted (TLS)
    /// The CORS headers of this request's answers (none for a route without
    /// a CORS rule); the router adds them to the responses it writes, a
    /// streaming route to the header it writes itself.
    beast_http::fields crossOrigin;
};

using RouteHandler = std::function<Response(const RouteRequest&)>;

/// A connection a streaming route takes over: the stream (plain or TLS, its
/// handshake made), the peer's name
/// for the log, and its place under the connection limits, which the
/// route's session holds for as long as the connection is open.
struct TakenConnection {
    ConnectionStream stream;
    std::string remote;
    ClientShares::Lease lease;
};
/// What a streaming route answers a GET with once its checks pass: a
/// function that takes the connection over and writes a response of its own
/// making (a multipart stream, a WebSocket).
using Takeover = std::function<void(TakenConnection&& connection)>;
/// A streaming route: throws HttpError or answers like any route for a
/// request it refuses, else hands back the Takeover. A HEAD that passes the
/// checks gets a 200 with `headContentType` and no body instead.
struct StreamRoute {
    std::function<std::variant<Response, Takeover>(const RouteRequest&)> start;
    std::string headContentType;  ///< the Content-Type a HEAD is told
};

/// Hands a deferred response to its connection: called exactly once, from
/// any thread.
using Responder = std::function<void(Response&&)>;
/// What a route whose answer is made off the network threads hands back
/// once its cheap checks pass: a function that queues the work and returns
/// at once. The work calls the Responder when it is done, with an error
/// response if it failed, so a slow answer never holds a network thread.
using Deferred = std::function<void(Responder)>;
/// A GET route that answers at once (a refusal, a cached answer) or later.
using DeferredHandler = std::function<std::variant<Response, Deferred>(const RouteRequest&)>;

/// How a route shares its answers with pages of other sites: the policy,
/// the rule for one request (which may depend on the volume it names), and
/// the response headers a page's script may read.
struct CrossOriginRoute {
    const CorsPolicy* policy = nullptr;
    std::function<CorsPolicy::Audience(const RouteRequest&)> audience;
    CorsPolicy::Fallback fallback = CorsPolicy::Fallback::None;
    std::string exposeHeaders;
};

/// Whether a route's requests count against the per-client shares
/// (ClientShares). Health checks and metrics are exempt: they are answered
/// to a client that has used its shares up, and on the reserve's connections.
enum class ShareRule { Counted, Exempt };

class Router {
  public:
    /// A GET route (HEAD is answered from it). A pattern segment "{x}"
    /// matches any one segment; the others match literally.
    void get(const std::string& pattern, RouteHandler handler,
             ShareRule shares = ShareRule::Counted);
    /// A GET route whose answer is a stream the handler's Takeover writes.
    void getStream(const std::string& pattern, StreamRoute route);
    /// A GET route whose answer may be made off the network threads.
    void getDeferred(const std::string& pattern, DeferredHandler handler);
    /// Shares the answers of the route registered as `pattern` with pages
    /// of other sites, as `rule` says. Throws std::logic_error for a pattern
    /// not registered.
    void shareCrossOrigin(const std::string& pattern, CrossOriginRoute rule);

    struct Result {
        Response response;
        std::string route;  ///< the pattern matched, or "unmatched", for metrics
        /// Set when a streaming route takes the connection: `response` is
        /// then not to be written.
        Takeover takeover;
        /// Set when the answer comes later: `response` is then not to be
        /// written; the Responder given to it receives the response with
        /// its version and keep-alive set (and no body for a HEAD).
        Deferred deferred;
    };
    /// The response to `request`, with its version and keep-alive set;
    /// `secure` says whether its connection is encrypted.
    Result dispatch(const Request& request, bool secure = false) const;

    /// The route a target would be dispatched to, before anything runs.
    struct Match {
        std::string route;  ///< the pattern, or "unmatched" (a bad target too)
        ShareRule shares = ShareRule::Counted;
    };
    Match find(std::string_view target) const;

  private:
    struct Route {
        std::string pattern;
        std::vector<std::string> segments;
        RouteHandler handler;
        StreamRoute stream;        ///< used when `handler` and `deferred` are empty
        DeferredHandler deferred;  ///< used when `handler` is empty
        ShareRule shares = ShareRule::Counted;
        std::optional<CrossOriginRoute> cors;
    };
    const Route* route(const RequestTarget& target) const;
    Response call(const Route& route, const RouteRequest& routed, Takeover* takeover,
                  Deferred* deferred) const;

    std::vector<Route> routes_;
};

}  // namespace mcvr::server
