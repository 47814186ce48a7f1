#pragma once
// The one byte range a cloud download may ask for (RFC 9110 Sec. 14):
// "bytes=FIRST-LAST", "bytes=FIRST-" or the suffix "bytes=-N". Any byte
// prefix of a cloud is a valid, coarser cloud, so a client (or a cache in
// front of the server) can fetch quality levels as ranges.

#include <cstdint>
#include <optional>
#include <string_view>

namespace mcvr::server {

/// Bytes [first, first + length) of a representation.
struct ByteRange {
    uint64_t first = 0;
    uint64_t length = 0;
};

/// What a Range header asks of a representation of `size` bytes.
struct RangeRequest {
    enum class Kind {
        Whole,          ///< no usable Range: send everything with 200
        Partial,        ///< send `range` with 206
        Unsatisfiable,  ///< no byte of the range exists: 416
    };
    Kind kind = Kind::Whole;
    ByteRange range;
};

/// Interprets a Range header value. Syntax the server does not serve
/// (other units, several ranges, malformed numbers) gives Whole, as the RFC
/// lets a server ignore Range; LAST past the end is cut to the end.
RangeRequest parseRange(std::string_view header, uint64_t size);

}  // namespace mcvr::server
