// Fuzz target: a server's control message (protocol/server_messages.h), as a
// client parses it. A message that parses must serialize to text that parses.

#include <cstdint>
#include <string_view>

#include "core/util/error.h"
#include "protocol/server_messages.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace mcvr::protocol;
    ServerMessage message;
    try {
        message = parseServerMessage(std::string_view(reinterpret_cast<const char*>(data), size));
    } catch (const mcvr::Error&) {
        return 0;
    }
    (void)parseServerMessage(serialize(message));
    return 0;
}
