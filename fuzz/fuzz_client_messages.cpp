// Fuzz target: a client's control message (protocol/client_messages.h). A
// message that parses must serialize to text that parses to the same message.

#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "core/util/error.h"
#include "protocol/client_messages.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace mcvr::protocol;
    ClientMessage message;
    try {
        message = parseClientMessage(std::string_view(reinterpret_cast<const char*>(data), size));
    } catch (const mcvr::Error&) {
        return 0;
    }
    if (parseClientMessage(serialize(message)) != message) std::abort();
    return 0;
}
