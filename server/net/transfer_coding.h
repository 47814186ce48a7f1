#pragma once
// The request bodies the server reads: framed by Content-Length, or by
// chunked alone. With any other transfer coding, or chunked applied twice,
// where the body ends would be a guess, and a proxy in front that guesses
// otherwise reads the rest as another request (request smuggling); such a
// request is refused and its connection closed.

#include "server/net/http_message.h"

namespace mcvr::server {

/// Throws HttpError: 501 not_implemented for a transfer coding other than
/// chunked, 400 bad_request for chunked given more than once or not last.
/// A request without Transfer-Encoding, or with chunked alone, passes.
void checkTransferCoding(const Request& request);

}  // namespace mcvr::server
