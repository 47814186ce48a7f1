#include "server/net/json_error.h"

#include <boost/beast/version.hpp>
#include <nlohmann/json.hpp>

namespace mcvr::server {

StringResponse jsonResponse(beast_http::status status, const nlohmann::json& body, unsigned version,
                            bool keepAlive) {
    StringResponse res{status, version};
    res.set(beast_http::field::server, "mcvr-server");
    res.set(beast_http::field::content_type, "application/json");
    res.set(beast_http::field::cache_control, "no-store");
    // Text from outside (names, targets) may be invalid UTF-8: replace, never throw.
    res.body() = body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
    res.keep_alive(keepAlive);
    res.prepare_payload();
    return res;
}

StringResponse errorResponse(beast_http::status status, const std::string& code,
                             const std::string& message, unsigned version, bool keepAlive) {
    const nlohmann::json body = {{"error", {{"code", code}, {"message", message}}}};
    return jsonResponse(status, body, version, keepAlive);
}

StringResponse errorResponse(const HttpError& error, unsigned version, bool keepAlive) {
    StringResponse res =
        errorResponse(error.status(), error.code(), error.what(), version, keepAlive);
    if (error.retryAfter > 0)
        res.set(beast_http::field::retry_after, std::to_string(error.retryAfter));
    if (!error.challenge.empty()) res.set(beast_http::field::www_authenticate, error.challenge);
    return res;
}

StringResponse errorResponseOf(std::exception_ptr error) {
    try {
        std::rethrow_exception(error);
    } catch (const HttpError& e) {
        return errorResponse(e);
    } catch (const ArgumentError& e) {
        return errorResponse(beast_http::status::bad_request, "bad_parameter", e.what());
    } catch (const std::exception& e) {
        return errorResponse(beast_http::status::internal_server_error, "internal",
                             std::string("internal error: ") + e.what());
    } catch (...) {
        return errorResponse(beast_http::status::internal_server_error, "internal",
                             "internal error: an exception of unknown type");
    }
}

}  // namespace mcvr::server
