#include "protocol/view_messages.h"

#include <nlohmann/json.hpp>

#include "protocol/parameter_error.h"

namespace mcvr::protocol {

using nlohmann::json;

Query parseViewMessage(std::string_view text) {
    const json j = json::parse(text.begin(), text.end(), nullptr, false);
    if (!j.is_object())
        throw ApiFailure(ApiError::BadMessage,
                         "a view is a JSON object of the render route's parameters");
    Query query;
    for (const auto& [key, value] : j.items()) {
        if (value.is_string())
            query[key] = value.get<std::string>();
        else if (value.is_number())
            query[key] = value.dump();
        else
            badParameter(key, "expected a number or a string");
    }
    return query;
}

std::string serialize(const ViewFrame& f) {
    const json text = {{"type", "frame"},
                       {"view", f.view},
                       {"frame", f.frame},
                       {"samples", f.samples},
                       {"estimatedRmse", f.estimatedRmse},
                       {"last", f.last},
                       {"contentType", f.contentType},
                       {"bytes", f.bytes}};
    return text.dump();
}

std::string serialize(const ViewError& e) {
    json text = {{"type", "error"},
                 {"view", e.view},
                 {"code", std::string(apiErrorName(e.code))},
                 {"message", e.message}};
    if (e.retryAfter > 0) text["retryAfter"] = e.retryAfter;
    return text.dump();
}

}  // namespace mcvr::protocol
