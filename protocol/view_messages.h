#pragma once
// The messages of the render WebSocket (GET /api/v1/volumes/{name}/render/ws,
// server/README.md): the client sends views, each a JSON text message
// holding the render route's query parameters; the server answers a view
// with frames, each a JSON text message followed by the image's bytes as
// a binary message, until the frame marked last, or with an error. A new
// view replaces the one before; frames of a replaced view are not sent.

#include <cstdint>
#include <string>
#include <string_view>

#include "protocol/api_error.h"
#include "protocol/image_query.h"

namespace mcvr::protocol {

/// A view is a small JSON object; a larger message is not one.
inline constexpr size_t kMaxViewMessageBytes = 64 * 1024;

/// The render route's query that a view message holds: strings as they
/// are, numbers in JSON's spelling. Throws ApiFailure "bad_message" for text
/// that is not a JSON object, ParameterError for a value that is neither a
/// number nor a string.
Query parseViewMessage(std::string_view text);

/// {"type": "frame", ...}: a frame of `view`, whose image follows as the
/// next binary message.
struct ViewFrame {
    uint64_t view = 0;
    uint64_t frame = 0;  ///< 1, 2, ... within the view
    uint64_t samples = 0;
    double estimatedRmse = 0.0;  ///< gray levels
    bool last = false;
    std::string contentType;
    uint64_t bytes = 0;  ///< of the binary message that follows
};
std::string serialize(const ViewFrame& frame);

/// {"type": "error", ...}: why `view` was refused or failed.
struct ViewError {
    uint64_t view = 0;
    ApiError code = ApiError::Internal;
    std::string message;
    int retryAfter = 0;  ///< seconds; 0 for none
};
std::string serialize(const ViewError& error);

}  // namespace mcvr::protocol
