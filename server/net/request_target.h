#pragma once
// The path and query of a request target, split and percent-decoded. This is
// where names from outside are first checked: a segment that decodes to a
// dot segment or holds a slash, backslash or NUL is refused, so that no
// route ever sees a name that could step outside a folder.

#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace mcvr::server {

struct RequestTarget {
    std::vector<std::string> segments;         ///< decoded path segments ("/a/b" -> {"a", "b"})
    std::map<std::string, std::string> query;  ///< decoded parameters
};

/// Decodes %XX escapes (and '+' as a space when `plusIsSpace`). Throws
/// HttpError 400 for a malformed escape.
std::string percentDecode(std::string_view text, bool plusIsSpace);

/// `text` as one path segment: every byte other than letters, digits and
/// `-._~!$&'()*+,;=:` escaped as %XX, so that the segment is valid in any
/// URL (IIIF asks for '@' escaped too) and parseTarget reads it back to
/// `text` (a '/', '\\' or NUL in it aside, which no segment may hold).
std::string percentEncodeSegment(std::string_view text);

/// Splits an origin-form target ("/path?query"). Throws HttpError 400 for
/// any other form ("*", absolute URLs), malformed escapes, a repeated query
/// parameter, and path segments that are ".", "..", or decode to text with
/// '/', '\\' or NUL in it (encoded slashes, "%2e%2e" included).
RequestTarget parseTarget(std::string_view target);

/// The path of a target without its query, for logs and metrics.
std::string_view targetPath(std::string_view target);

}  // namespace mcvr::server
