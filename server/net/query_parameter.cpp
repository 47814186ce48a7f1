#include "server/net/query_parameter.h"

namespace mcvr::server {

void badParameter(const std::string& name, const std::string& message) {
    throw HttpError(beast_http::status::bad_request, "bad_parameter",
                    "parameter '" + name + "': " + message);
}

}  // namespace mcvr::server
