// mcvr-client --window under Xvfb (Mesa's software OpenGL): the client
// streams from a real loopback server into a real window, reads the
// window's pixels back from its framebuffer once the stream is done, and
// those pixels must be final.png's. Skipped, saying why, where the build
// has no window support or xvfb-run is not installed.

#include <algorithm>
#include <cstdlib>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "client/image_window.h"
#include "core/render/image_io.h"
#include "tests/server/server_fixture.h"
#include "tests/support/child_process.h"

namespace mcvr::test {
namespace {

bool onPath(const std::string& program) {
    return std::system(("command -v " + program + " >/dev/null 2>&1").c_str()) == 0;
}

class ClientWindow : public ServerFixture {
  protected:
    TempDir out;
};

TEST_F(ClientWindow, ScreenshotOfTheWindowIsTheFinalImage) {
    if (!client::windowSupported())
        GTEST_SKIP() << "mcvr-client was built without GLFW (-DMCVR_WINDOW=OFF or no libglfw3-dev)";
    if (!onPath("xvfb-run")) GTEST_SKIP() << "xvfb-run is not installed (Debian package xvfb)";
    startServer();
    for (const char* mode : {"xray", "shaded"}) {
        SCOPED_TRACE(mode);
        const auto dir = out.path() / mode;
        const auto shot = out.path() / (std::string(mode) + "-window.png");
        const ProgramRun r = runProgram(
            "LIBGL_ALWAYS_SOFTWARE=1 xvfb-run -a -s '-screen 0 320x240x24' " +
                std::string(MCVR_CLIENT_EXE),
            "view http://127.0.0.1:" + std::to_string(port) +
                "/api/v1/volumes/blob --cloud-samples 256K --samples 60000 --size 72x56 "
                "--azimuth 40 --mode " +
                mode + " --out " + dir.string() + " --window --window-screenshot " + shot.string());
        ASSERT_EQ(r.exitCode, 0) << r.output;
        const ImageData<uint8_t> window = readImage8(shot.string());
        const ImageData<uint8_t> final = readImage8((dir / "final.png").string());
        ASSERT_EQ(window.width, final.width);
        ASSERT_EQ(window.height, final.height);
        ASSERT_EQ(window.channels, 3);
        // A gray image shows as R = G = B.
        size_t differing = 0;
        for (size_t p = 0; p < size_t(final.width) * size_t(final.height); ++p)
            for (int c = 0; c < 3; ++c) {
                const uint8_t expected =
                    final.data[p * size_t(final.channels) + size_t(final.channels == 3 ? c : 0)];
                differing += window.data[p * 3 + size_t(c)] != expected;
            }
        EXPECT_EQ(differing, 0u);
        EXPECT_GT(*std::max_element(final.data.begin(), final.data.end()), 0);
    }
}

}  // namespace
}  // namespace mcvr::test
