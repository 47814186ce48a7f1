#include "server/net/json_error.h"

#include <boost/beast/version.hpp>
#include <nlohmann/json.hpp>

#include "protocol/parameter_error.h"

namespace mcvr::server {

beast_http::status HttpError::status() const {
    return beast_http::int_to_status(unsigned(protocol::apiErrorStatus(code())));
}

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

StringResponse errorResponse(ApiError code, const std::string& message, unsigned version,
                             bool keepAlive) {
    StringResponse res{beast_http::int_to_status(unsigned(protocol::apiErrorStatus(code))),
                       version};
    res.set(beast_http::field::server, "mcvr-server");
    res.set(beast_http::field::content_type, "application/json");
    res.set(beast_http::field::cache_control, "no-store");
    res.body() = protocol::apiErrorBody(code, message);
    res.keep_alive(keepAlive);
    res.prepare_payload();
    return res;
}

StringResponse errorResponse(const HttpError& error, unsigned version, bool keepAlive) {
    StringResponse res = errorResponse(error.code(), error.what(), version, keepAlive);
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
    } catch (const protocol::ApiFailure& e) {
        return errorResponse(e.code(), e.what());
    } catch (const protocol::ParameterError& e) {
        return errorResponse(ApiError::BadParameter, e.what());
    } catch (const ArgumentError& e) {
        return errorResponse(ApiError::BadParameter, e.what());
    } catch (const std::exception& e) {
        return errorResponse(ApiError::Internal, std::string("internal error: ") + e.what());
    } catch (...) {
        return errorResponse(ApiError::Internal, "internal error: an exception of unknown type");
    }
}

}  // namespace mcvr::server
