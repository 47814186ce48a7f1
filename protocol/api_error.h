#pragma once
// The errors of the HTTP API: a stable code that programs can test, the one
// HTTP status each code comes with, and the JSON shape every error reply
// has: {"error": {"code": "bad_parameter", "message": "..."}}. The stream's
// own `error` messages have their codes in protocol_error.h.

#include <optional>
#include <string>
#include <string_view>

#include "core/util/error.h"

namespace mcvr::protocol {

enum class ApiError {
    BadRequest,           ///< 400 "bad_request": a malformed HTTP request
    BadTarget,            ///< 400 "bad_target": a request target that cannot be decoded
    BadParameter,         ///< 400 "bad_parameter": a query parameter's value (ParameterError)
    BadName,              ///< 400 "bad_name": text that cannot be a volume name
    BadHash,              ///< 400 "bad_hash": text that cannot be a cloud hash
    BadIdentifier,        ///< 400 "bad_identifier": an IIIF identifier that is not one
    BadMessage,           ///< 400 "bad_message": a render WebSocket message that is not valid
    Unauthorized,         ///< 401 "unauthorized": a guarded volume without a token
    ForbiddenOrigin,      ///< 403 "forbidden_origin": a WebSocket upgrade from another site's page
    TooManyClouds,        ///< 403 "too_many_clouds": a volume's clouds built on request
    TicketExpired,        ///< 403 "ticket_expired": a signed URL past its expiry
    TicketRevoked,        ///< 403 "ticket_revoked": a signed URL whose token was withdrawn
    NotFound,             ///< 404 "not_found": no such route, volume or cloud
    MethodNotAllowed,     ///< 405 "method_not_allowed": only GET and HEAD
    NotAcceptable,        ///< 406 "not_acceptable": an Accept header no format meets
    BodyTooLarge,         ///< 413 "body_too_large"
    RangeNotSatisfiable,  ///< 416 "range_not_satisfiable": no byte of the range exists
    MisdirectedRequest,   ///< 421 "misdirected_request": a Host that names no name of this server
    UpgradeRequired,      ///< 426 "upgrade_required": a WebSocket route without the upgrade
    TooManyRequests,      ///< 429 "too_many_requests": the client's request rate share
    HeaderTooLarge,       ///< 431 "header_too_large"
    BuildFailed,          ///< 500 "build_failed": preprocessing the cloud failed
    Internal,             ///< 500 "internal": a bug or an I/O failure on the server
    NotImplemented,       ///< 501 "not_implemented": a transfer coding the server does not read
    TooManyConnections,   ///< 503 "too_many_connections": the connection limit
    NotReady,             ///< 503 "not_ready": the cloud is being built or checked
    Busy,                 ///< 503 "busy": the queue is full
    DeadlineExceeded,     ///< 503 "deadline_exceeded": the render deadline passed
    ShuttingDown,         ///< 503 "shutting_down": the server is stopping
    CacheFull,            ///< 507 "cache_full": no room for the cloud in the cache's disk budget
};

/// A request the API refuses, with the code to answer it with. The server
/// adds what its reply needs besides (server/net/json_error.h's HttpError).
class ApiFailure : public Error {
  public:
    ApiFailure(ApiError code, const std::string& message) : Error(message), code_(code) {}

    ApiError code() const { return code_; }

  private:
    ApiError code_;
};

/// The code's wire name ("bad_parameter", ...).
std::string_view apiErrorName(ApiError code);
/// The HTTP status the code is sent with (400, 401, ...).
int apiErrorStatus(ApiError code);

/// The JSON text of an error reply, with a newline.
std::string apiErrorBody(ApiError code, std::string_view message);

/// What an error reply says, as a client reads it.
struct ApiErrorReply {
    std::string code;
    std::string message;
};
/// The code and message of an error reply's body, or nothing when the body
/// is not one (a proxy's HTML page, say).
std::optional<ApiErrorReply> parseApiErrorBody(std::string_view body);

}  // namespace mcvr::protocol
