#pragma once
// The server's error replies, in the shape protocol/api_error.h defines:
// {"error": {"code": "...", "message": "..."}} with the code's status.
// Routes throw HttpError (or ParameterError, or ArgumentError); the router
// turns it, and any other exception as a 500, into a response, so no route
// builds error bodies itself and no error escapes a connection.

#include <exception>
#include <nlohmann/json_fwd.hpp>
#include <string>

#include "core/util/error.h"
#include "protocol/api_error.h"
#include "server/net/http_message.h"

namespace mcvr::server {

using protocol::ApiError;

/// An error to report to the client: its code (which fixes the HTTP
/// status), a message a person can act on, and the reply's extra headers.
class HttpError : public protocol::ApiFailure {
  public:
    using ApiFailure::ApiFailure;

    beast_http::status status() const;
    /// Seconds for a Retry-After header (503), 0 for none.
    int retryAfter = 0;
    /// A WWW-Authenticate challenge (401), empty for none.
    std::string challenge;
};

/// A JSON response with Content-Type, Content-Length and keep-alive set.
StringResponse jsonResponse(beast_http::status status, const nlohmann::json& body,
                            unsigned version = 11, bool keepAlive = true);

/// The error reply for `code` and `message`.
StringResponse errorResponse(ApiError code, const std::string& message, unsigned version = 11,
                             bool keepAlive = true);
StringResponse errorResponse(const HttpError& error, unsigned version = 11, bool keepAlive = true);

/// The reply to a failed route, wherever it ran: an HttpError as itself,
/// any other ApiFailure by its code, a ParameterError or an ArgumentError as
/// 400 bad_parameter, anything else as 500 internal.
StringResponse errorResponseOf(std::exception_ptr error);

}  // namespace mcvr::server
