#include "core/cloud/sample_attribute.h"

#include <array>
#include <utility>

#include "core/util/error.h"

namespace mcvr {
namespace {

// Additive: a new attribute gets a new name, an existing one never changes size.
constexpr std::array<std::pair<std::string_view, int>, 3> kRegistry = {{
    {"normal_oct16", 2},
    {"normal_oct32", 4},
    {"gradmag_f16", 2},
}};

}  // namespace

bool isKnownAttribute(std::string_view name) {
    for (const auto& [known, bytes] : kRegistry)
        if (known == name) return true;
    return false;
}

int attributeBytes(std::string_view name) {
    for (const auto& [known, bytes] : kRegistry)
        if (known == name) return bytes;
    std::string list;
    for (const auto& entry : kRegistry)
        list += (list.empty() ? "" : ", ") + std::string(entry.first);
    throw CloudError("unknown sample attribute '" + std::string(name) + "': this build knows " +
                     list + "; a cloud with other attributes needs a newer mcvr");
}

std::vector<std::string> knownAttributes() {
    std::vector<std::string> names;
    for (const auto& entry : kRegistry) names.emplace_back(entry.first);
    return names;
}

}  // namespace mcvr
