#pragma once
// A native window that shows the client's image as it refines, and
// reports the pointer's drags so that the client can turn the view. The client
// builds without a windowing system: this header is always there, and
// openImageWindow() throws when the build has no GLFW (MCVR_WINDOW off or
// GLFW not found), so that only --window needs it.

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "core/render/camera.h"

namespace mcvr::client {

/// The pointer's motion with the left button held, in window pixels.
struct PointerDrag {
    double dx = 0.0, dy = 0.0;  ///< right and down are positive
    bool held = false;          ///< the button is down now
};

class ImageWindow {
  public:
    virtual ~ImageWindow() = default;

    /// Draws `pixels` (W*H*channels bytes, row 0 at the top, 1 or 3
    /// channels) one screen pixel per image pixel, sets the title and
    /// handles the window's pending events.
    virtual void show(std::span<const uint8_t> pixels, int channels, const std::string& title) = 0;
    /// Whether the user has closed the window.
    virtual bool closed() = 0;
    /// Handles the window's events, waiting at most `seconds` for one.
    virtual void waitEvents(double seconds) = 0;
    /// The drag since the last call (events handled so far), and whether
    /// the button is still held.
    virtual PointerDrag takeDrag() = 0;
    /// The window's pixels as drawn, read back from its framebuffer: W*H*3
    /// bytes (R, G, B), row 0 at the top.
    virtual std::vector<uint8_t> screenshot() = 0;
};

/// Whether this build can open windows.
bool windowSupported();

/// Opens a window of `size` pixels titled `title`. Throws Error when the
/// build has no window support or no display can be opened (the message
/// says which, and what to do).
std::unique_ptr<ImageWindow> openImageWindow(ImageSize size, const std::string& title);

}  // namespace mcvr::client
