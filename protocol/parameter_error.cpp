#include "protocol/parameter_error.h"

namespace mcvr::protocol {

void badParameter(const std::string& name, const std::string& message) {
    throw ParameterError(name, message);
}

}  // namespace mcvr::protocol
