#pragma once
// The server's error replies: {"error": {"code": "...", "message": "..."}}
// with a fitting status. Routes throw HttpError; the session turns it (and
// any other exception, as a 500) into a response, so no route has to build
// error bodies itself and no error escapes a connection.

#include <exception>
#include <nlohmann/json_fwd.hpp>
#include <string>

#include "core/util/error.h"
#include "server/net/http_message.h"

namespace mcvr::server {

/// An error to report to the client: the HTTP status, a stable code that
/// programs can test ("bad_parameter", "not_found", ...) and a message a
/// person can act on.
class HttpError : public Error {
  public:
    HttpError(beast_http::status status, std::string code, const std::string& message)
        : Error(message), status_(status), code_(std::move(code)) {}

    beast_http::status status() const { return status_; }
    const std::string& code() const { return code_; }
    /// Seconds for a Retry-After header (503), 0 for none.
    int retryAfter = 0;
    /// A WWW-Authenticate challenge (401), empty for none.
    std::string challenge;

  private:
    beast_http::status status_;
    std::string code_;
};

/// A JSON response with Content-Type, Content-Length and keep-alive set.
StringResponse jsonResponse(beast_http::status status, const nlohmann::json& body,
                            unsigned version = 11, bool keepAlive = true);

/// The error object for `status`, `code` and `message` as a response.
StringResponse errorResponse(beast_http::status status, const std::string& code,
                             const std::string& message, unsigned version = 11,
                             bool keepAlive = true);
StringResponse errorResponse(const HttpError& error, unsigned version = 11, bool keepAlive = true);

/// The reply to a failed route, wherever it ran: an HttpError as itself, an
/// ArgumentError as 400 bad_parameter, anything else as 500 internal.
StringResponse errorResponseOf(std::exception_ptr error);

}  // namespace mcvr::server
