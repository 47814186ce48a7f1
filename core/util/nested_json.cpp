#include "core/util/nested_json.h"

#include <string>

namespace mcvr {

nlohmann::json parseNestedJson(std::string_view text, int maxDepth) {
    const nlohmann::json::parser_callback_t guard =
        [maxDepth](int depth, nlohmann::json::parse_event_t, nlohmann::json&) {
            if (depth > maxDepth)
                throw JsonTooDeep("arrays and objects nest deeper than " +
                                  std::to_string(maxDepth) + " levels");
            return true;
        };
    return nlohmann::json::parse(text.begin(), text.end(), guard);
}

}  // namespace mcvr
