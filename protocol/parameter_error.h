#pragma once
// Errors about one named parameter of a request (a query parameter of the
// HTTP API, an IIIF path segment): every parser reports a bad value by
// naming the parameter, and the HTTP side answers it 400 "bad_parameter"
// with that text, whichever parser found the problem.

#include <string>

#include "core/util/error.h"

namespace mcvr::protocol {

/// "parameter 'NAME': MESSAGE".
class ParameterError : public Error {
  public:
    ParameterError(const std::string& name, const std::string& message)
        : Error("parameter '" + name + "': " + message), name_(name) {}

    const std::string& name() const { return name_; }

  private:
    std::string name_;
};

/// Throws ParameterError(name, message).
[[noreturn]] void badParameter(const std::string& name, const std::string& message);

/// f(), with any other Error it throws (core parsers name the option in
/// their messages) turned into badParameter(name, ...).
template <typename F>
auto parsedParameter(const std::string& name, F&& f) {
    try {
        return f();
    } catch (const ParameterError&) {
        throw;
    } catch (const Error& e) {
        badParameter(name, e.what());
    }
}

}  // namespace mcvr::protocol
