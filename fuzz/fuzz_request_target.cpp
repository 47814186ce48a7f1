// Fuzz target: a request target (path and query) as an HTTP request line
// carries it, split and percent-decoded (server/net/request_target.h).

#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "core/util/error.h"
#include "server/net/json_error.h"
#include "server/net/request_target.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    if (mcvr::server::targetPath(text).size() > text.size()) std::abort();
    try {
        const mcvr::server::RequestTarget target = mcvr::server::parseTarget(text);
        // What the parser promises every route: no name that steps outside a folder.
        for (const std::string& s : target.segments)
            if (s == "." || s == ".." ||
                s.find_first_of(std::string_view("/\\\0", 3)) != std::string::npos)
                std::abort();
    } catch (const mcvr::Error&) {
    }
    return 0;
}
