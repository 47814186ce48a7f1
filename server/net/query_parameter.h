#pragma once
// Errors about one query parameter: every route reports a bad value as
// 400 "bad_parameter" with a message that names the parameter, whichever
// parser found the problem.

#include <string>

#include "core/util/error.h"
#include "server/net/json_error.h"

namespace mcvr::server {

/// Throws HttpError 400 "bad_parameter": "parameter 'NAME': MESSAGE".
[[noreturn]] void badParameter(const std::string& name, const std::string& message);

/// f(), with any other Error it throws (core parsers name the option in
/// their messages) turned into badParameter(name, ...).
template <typename F>
auto parsedParameter(const std::string& name, F&& f) {
    try {
        return f();
    } catch (const HttpError&) {
        throw;
    } catch (const Error& e) {
        badParameter(name, e.what());
    }
}

}  // namespace mcvr::server
