#include "server/net/transfer_coding.h"

#include <algorithm>
#include <cctype>
#include <string>
#include <vector>

#include "server/net/json_error.h"

namespace mcvr::server {
namespace {

// The codings of every Transfer-Encoding field, in order, lower case and
// without parameters; empty list elements are allowed and skipped.
std::vector<std::string> codingsOf(const Request& request) {
    std::vector<std::string> codings;
    const auto fields = request.equal_range(beast_http::field::transfer_encoding);
    for (auto field = fields.first; field != fields.second; ++field) {
        const std::string_view value = field->value();
        for (size_t begin = 0; begin <= value.size();) {
            const size_t end = std::min(value.find(',', begin), value.size());
            std::string coding;
            for (char c : value.substr(begin, end - begin)) {
                if (c == ';') break;
                if (c != ' ' && c != '\t')
                    coding += char(std::tolower(static_cast<unsigned char>(c)));
            }
            if (!coding.empty()) codings.push_back(coding);
            begin = end + 1;
        }
    }
    return codings;
}

}  // namespace

void checkTransferCoding(const Request& request) {
    const std::vector<std::string> codings = codingsOf(request);
    if (codings.empty() || codings == std::vector<std::string>{"chunked"}) return;
    for (const std::string& c : codings)
        if (c != "chunked")
            throw HttpError(ApiError::NotImplemented,
                            "the transfer coding '" + c +
                                "' is not supported: send the body with Content-Length, or "
                                "with Transfer-Encoding: chunked alone");
    throw HttpError(ApiError::BadRequest, "Transfer-Encoding gives chunked " +
                                              std::to_string(codings.size()) +
                                              " times: a body is chunked once at most");
}

}  // namespace mcvr::server
