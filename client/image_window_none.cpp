// openImageWindow() of a build without GLFW: the client works, --window
// says how to get it.

#include "client/image_window.h"

#include "core/util/error.h"

namespace mcvr::client {

bool windowSupported() {
    return false;
}

std::unique_ptr<ImageWindow> openImageWindow(ImageSize, const std::string&) {
    throw Error(
        "this mcvr-client was built without a window (GLFW was not found): install "
        "libglfw3-dev and libgl-dev (scripts/install-deps.sh) and build again with "
        "-DMCVR_WINDOW=ON, or drop --window");
}

}  // namespace mcvr::client
