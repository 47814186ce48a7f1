#pragma once
// The request and response types the server's routes and sessions trade in.
// A route answers with one of three bodies: text (JSON, metrics), a byte
// range of a cloud file, or nothing (HEAD, 304).

#include <string_view>
#include <variant>

#include <boost/beast/http/empty_body.hpp>
#include <boost/beast/http/message.hpp>
#include <boost/beast/http/string_body.hpp>

#include "server/net/file_range_body.h"

namespace mcvr::server {

namespace beast_http = boost::beast::http;

using Request = beast_http::request<beast_http::string_body>;
using StringResponse = beast_http::response<beast_http::string_body>;
using FileResponse = beast_http::response<FileRangeBody>;
using EmptyResponse = beast_http::response<beast_http::empty_body>;
using Response = std::variant<StringResponse, FileResponse, EmptyResponse>;

/// `s` without the spaces and tabs at its ends (HTTP's optional
/// whitespace around a field value or a list element).
std::string_view trimWhitespace(std::string_view s);

/// The status of any of the three.
beast_http::status responseStatus(const Response& response);

/// The response to a HEAD request: the same header (Content-Length
/// included), no body.
Response headOnly(Response&& response);

}  // namespace mcvr::server
