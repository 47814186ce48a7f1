#pragma once
// The one exception the protocol library throws, and the error codes an
// `error` message carries. A connection's boundary catches ProtocolError,
// reports it to the peer (code and message) and closes or carries on.

#include <string>
#include <string_view>

#include "core/util/error.h"

namespace mcvr::protocol {

/// Why a request failed, as the `error` message's "code" names it.
enum class ErrorCode {
    BadMessage,        ///< "bad_message": malformed JSON, field or frame
    BadRequest,        ///< "bad_request": well formed but not valid now (state, range)
    NotFound,          ///< "not_found": no such volume or cloud
    LimitExceeded,     ///< "limit_exceeded": a size, count or queue cap
    Busy,              ///< "busy": too many connections or jobs; retry later
    Timeout,           ///< "timeout": the peer was idle or too slow
    PreprocessFailed,  ///< "preprocess_failed": the cloud could not be built
    ShuttingDown,      ///< "shutting_down": the server is stopping
    Internal,          ///< "internal": a bug or an I/O failure on the server
};

/// The wire name of a code ("bad_message", ...).
std::string_view errorCodeName(ErrorCode code);
/// The code of a wire name; throws ProtocolError listing the known names.
ErrorCode parseErrorCode(std::string_view name);
/// Every wire name, quoted and comma-separated, for messages.
std::string errorCodeNames();

/// A message or frame that breaks the contract, or a request the contract
/// refuses. The message names the message type or frame field, the value
/// found and what was expected.
class ProtocolError : public Error {
  public:
    explicit ProtocolError(const std::string& message, ErrorCode code = ErrorCode::BadMessage)
        : Error(message), code_(code) {}

    ErrorCode code() const { return code_; }

  private:
    ErrorCode code_;
};

}  // namespace mcvr::protocol
