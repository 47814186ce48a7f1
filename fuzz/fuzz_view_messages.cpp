// Fuzz target: a view message of the render WebSocket (protocol/view_messages.h),
// then the image query it becomes, as the render socket decodes it.

#include <cstdint>
#include <string_view>

#include "core/util/error.h"
#include "protocol/image_query.h"
#include "protocol/view_messages.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace mcvr::protocol;
    try {
        const Query query =
            parseViewMessage(std::string_view(reinterpret_cast<const char*>(data), size));
        (void)parseImageQuery(query, "", ImageCaps{});
    } catch (const mcvr::Error&) {
    }
    return 0;
}
