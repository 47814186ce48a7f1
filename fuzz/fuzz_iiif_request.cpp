// Fuzz target: an IIIF image request (protocol/iiif_request.h), given as its
// path "{identifier}/{region}/{size}/{rotation}/{quality}.{format}", and the
// info.json of its identifier.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/util/error.h"
#include "protocol/iiif_request.h"

namespace {

std::vector<std::string> fiveParts(std::string_view text) {
    std::vector<std::string> parts;
    for (int i = 0; i < 4; ++i) {
        const size_t slash = text.find('/');
        parts.emplace_back(text.substr(0, slash));
        text = slash == std::string_view::npos ? std::string_view() : text.substr(slash + 1);
    }
    parts.emplace_back(text);
    return parts;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::vector<std::string> p =
        fiveParts(std::string_view(reinterpret_cast<const char*>(data), size));
    const mcvr::protocol::ImageCaps caps;
    try {
        const mcvr::protocol::IiifIdentifier id = mcvr::protocol::parseIiifIdentifier(p[0]);
        const mcvr::protocol::ImageQuery query =
            mcvr::protocol::iiifImageQuery(id, p[1], p[2], p[3], p[4], caps);
        (void)query.samplesWanted();
        (void)mcvr::protocol::iiifInfo("http://host/iiif/3/" + p[0], caps).dump();
    } catch (const mcvr::Error&) {
    }
    return 0;
}
