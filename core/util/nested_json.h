#pragma once
// JSON text from outside, parsed with a cap on how deeply its arrays and
// objects nest. The parser keeps its own stack, but dumping a value (as an
// error message does to show what it found) recurses once per level, so a
// file or message of a few hundred kilobytes of brackets would otherwise
// overflow the stack of whatever shows it.

#include <string_view>

#include <nlohmann/json.hpp>

#include "core/util/error.h"

namespace mcvr {

/// Thrown by parseNestedJson for text that nests deeper than its cap.
class JsonTooDeep : public Error {
  public:
    using Error::Error;
};

/// Parses `text`. Throws JsonTooDeep when arrays and objects nest deeper
/// than `maxDepth` levels, nlohmann::json's parse_error when it is not
/// JSON, and its out_of_range when a number lies beyond a double's range
/// (1e400): catch nlohmann::json::exception for both.
nlohmann::json parseNestedJson(std::string_view text, int maxDepth);

}  // namespace mcvr
