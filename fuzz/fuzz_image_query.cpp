// Fuzz target: the query of an image request (protocol/image_query.h). The
// input's first line is the Accept header, the rest the query string.

#include <cstdint>
#include <string>
#include <string_view>

#include "core/util/error.h"
#include "protocol/image_query.h"
#include "server/net/request_target.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    const size_t newline = text.find('\n');
    const std::string accept(text.substr(0, newline));
    const std::string rest(newline == std::string_view::npos ? "" : text.substr(newline + 1));
    try {
        const auto query = mcvr::server::parseTarget("/api/v1/volumes/v/render?" + rest).query;
        const mcvr::protocol::ImageQuery image =
            mcvr::protocol::parseImageQuery(query, accept, mcvr::protocol::ImageCaps{});
        (void)image.samplesWanted();
    } catch (const mcvr::Error&) {
    }
    (void)mcvr::protocol::formatForAccept(accept);
    return 0;
}
