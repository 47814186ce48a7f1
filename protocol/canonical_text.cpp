#include "protocol/canonical_text.h"

#include <cstdio>

namespace mcvr::protocol {

std::string canonicalNumber(double value) {
    char text[32];
    std::snprintf(text, sizeof text, "%.17g", value);
    return text;
}

}  // namespace mcvr::protocol
