// openImageWindow() through GLFW and legacy OpenGL: the image is drawn with
// glDrawPixels, one framebuffer pixel per image pixel (scaled by whole
// steps on a high-density screen), which needs nothing beyond OpenGL 1.1
// and so runs on Mesa's software rasterizer under Xvfb.

#include <GLFW/glfw3.h>

#include <algorithm>
#include <mutex>

#include "client/image_window.h"
#include "core/util/error.h"

namespace mcvr::client {
namespace {

std::string glfwFailure() {
    const char* text = nullptr;
    glfwGetError(&text);
    return text ? text : "no reason given";
}

class GlfwWindow final : public ImageWindow {
  public:
    GlfwWindow(ImageSize size, const std::string& title) : size_(size) {
        if (!glfwInit())
            throw Error("cannot open a window: " + glfwFailure() +
                        " (is DISPLAY set? under no display, run with xvfb-run)");
        glfwWindowHint(GLFW_RESIZABLE, GLFW_FALSE);
        window_ = glfwCreateWindow(size.width, size.height, title.c_str(), nullptr, nullptr);
        if (!window_) {
            const std::string why = glfwFailure();
            glfwTerminate();
            throw Error("cannot open a " + toString(size) + " window: " + why);
        }
        glfwMakeContextCurrent(window_);
        glfwSwapInterval(0);  // the stream, not the display, sets the pace
        glfwSetWindowUserPointer(window_, this);
        glfwSetMouseButtonCallback(window_, [](GLFWwindow* w, int button, int action, int) {
            if (button == GLFW_MOUSE_BUTTON_LEFT) self(w).onButton(action == GLFW_PRESS);
        });
        glfwSetCursorPosCallback(window_,
                                 [](GLFWwindow* w, double x, double y) { self(w).onCursor(x, y); });
    }

    ~GlfwWindow() override {
        glfwDestroyWindow(window_);
        glfwTerminate();
    }

    void show(std::span<const uint8_t> pixels, int channels, const std::string& title) override {
        glfwSetWindowTitle(window_, title.c_str());
        shown_.assign(pixels.begin(), pixels.end());
        shownChannels_ = channels;
        draw(pixels, channels);
        glfwSwapBuffers(window_);
        glfwPollEvents();
    }

    bool closed() override {
        glfwPollEvents();
        return glfwWindowShouldClose(window_);
    }

    void waitEvents(double seconds) override { glfwWaitEventsTimeout(seconds); }

    PointerDrag takeDrag() override {
        PointerDrag d = drag_;
        d.held = held_;
        drag_ = {};
        return d;
    }

    std::vector<uint8_t> screenshot() override {
        std::vector<uint8_t> rgb(size_t(size_.pixels()) * 3);
        // The image sits at the top-left corner; a window system may have
        // made the window larger than asked for.
        int w = 0, h = 0;
        glfwGetFramebufferSize(window_, &w, &h);
        // The back buffer, drawn again with what is on screen: reading the
        // front buffer gives black on some X servers (Xvfb among them).
        draw(shown_, shownChannels_);
        glFinish();
        glReadBuffer(GL_BACK);
        glPixelStorei(GL_PACK_ALIGNMENT, 1);
        glReadPixels(0, h - size_.height, size_.width, size_.height, GL_RGB, GL_UNSIGNED_BYTE,
                     rgb.data());
        // OpenGL's rows run bottom to top; images here run top to bottom.
        const size_t row = size_t(size_.width) * 3;
        for (int y = 0; y < size_.height / 2; ++y)
            std::swap_ranges(rgb.begin() + y * row, rgb.begin() + (y + 1) * row,
                             rgb.end() - (y + 1) * row);
        return rgb;
    }

  private:
    static GlfwWindow& self(GLFWwindow* w) {
        return *static_cast<GlfwWindow*>(glfwGetWindowUserPointer(w));
    }

    // The drag runs from where the cursor events last put the pointer, not
    // from where the pointer is when the press is handled: a busy client
    // handles events late, and asking the window system then would skip
    // the motion queued meanwhile.
    void onButton(bool pressed) {
        held_ = pressed;
        if (pressed && !cursorKnown_) glfwGetCursorPos(window_, &cursorX_, &cursorY_);
        cursorKnown_ = true;
    }

    void onCursor(double x, double y) {
        if (held_) {
            drag_.dx += x - cursorX_;
            drag_.dy += y - cursorY_;
        }
        cursorX_ = x;
        cursorY_ = y;
        cursorKnown_ = true;
    }

    void draw(std::span<const uint8_t> pixels, int channels) {
        // Gray as R = G = B, so that both kinds of image take one path
        // through the pixel pipeline.
        if (channels == 1) {
            rgb_.resize(pixels.size() * 3);
            for (size_t i = 0; i < pixels.size(); ++i)
                rgb_[3 * i] = rgb_[3 * i + 1] = rgb_[3 * i + 2] = pixels[i];
            pixels = rgb_;
        }
        int w = 0, h = 0;
        glfwGetFramebufferSize(window_, &w, &h);
        const float scale = float(std::max(1, w / std::max(1, size_.width)));
        glViewport(0, 0, w, h);
        glClearColor(0, 0, 0, 1);
        glClear(GL_COLOR_BUFFER_BIT);
        glMatrixMode(GL_PROJECTION);
        glLoadIdentity();
        glOrtho(0, w, 0, h, -1, 1);
        glMatrixMode(GL_MODELVIEW);
        glLoadIdentity();
        // Row 0 at the top: start at the top-left corner and draw downward.
        glRasterPos2i(0, h);
        glPixelZoom(scale, -scale);
        glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
        glDrawPixels(size_.width, size_.height, GL_RGB, GL_UNSIGNED_BYTE, pixels.data());
    }

    ImageSize size_;
    GLFWwindow* window_ = nullptr;
    std::vector<uint8_t> rgb_;    ///< a gray image expanded to R, G, B
    std::vector<uint8_t> shown_;  ///< what show() drew last
    int shownChannels_ = 1;
    bool held_ = false;  ///< the left button is down
    double cursorX_ = 0.0, cursorY_ = 0.0;
    bool cursorKnown_ = false;
    PointerDrag drag_;  ///< motion while held, since the last takeDrag()
};

}  // namespace

bool windowSupported() {
    return true;
}

std::unique_ptr<ImageWindow> openImageWindow(ImageSize size, const std::string& title) {
    return std::make_unique<GlfwWindow>(size, title);
}

}  // namespace mcvr::client
