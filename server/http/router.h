#pragma once
// The route table: path patterns ("/api/v1/volumes/{name}") mapped to plain
// functions from a request to a response. dispatch() never throws: a bad
// target is a 400, an unknown path a 404, a method other than GET or HEAD a
// 405, and an exception from a handler its JSON error (HttpError) or a 500.

#include <functional>
#include <string>
#include <vector>

#include "server/http/http_message.h"
#include "server/http/request_target.h"

namespace mcvr::http {

/// What a handler is given: the request, its decoded target, and the
/// values of the pattern's {placeholders} in order.
struct RouteRequest {
    const Request& request;
    const RequestTarget& target;
    std::vector<std::string> params;
};

using RouteHandler = std::function<Response(const RouteRequest&)>;

class Router {
  public:
    /// A GET route (HEAD is answered from it). A pattern segment "{x}"
    /// matches any one segment; the others match literally.
    void get(const std::string& pattern, RouteHandler handler);

    struct Result {
        Response response;
        std::string route;  ///< the pattern matched, or "unmatched", for metrics
    };
    /// The response to `request`, with its version and keep-alive set.
    Result dispatch(const Request& request) const;

  private:
    struct Route {
        std::string pattern;
        std::vector<std::string> segments;
        RouteHandler handler;
    };
    Response call(const Route& route, const Request& request, const RequestTarget& target) const;

    std::vector<Route> routes_;
};

}  // namespace mcvr::http
