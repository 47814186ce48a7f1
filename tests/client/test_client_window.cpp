// mcvr-client --window under Xvfb (Mesa's software OpenGL): the client
// streams from a real loopback server into a real window, reads the
// window's pixels back from its framebuffer once the stream is done, and
// those pixels must be final.png's (a residual view's too); and xdotool
// drags the real pointer across the window while a slow link streams, after
// which the pixels must be the offline render of the same prefix at the
// view the drag turned to, X-ray and shaded.
// Skipped, saying why, where the build has no window support or xvfb-run
// (or, for the drag, xdotool or the throttling proxy) is missing.

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "client/image_window.h"
#include "client/orbit_view.h"
#include "core/cloud/cloud_reader.h"
#include "core/image/image_io.h"
#include "core/image/image_quantization.h"
#include "core/shading/display_brightness.h"
#include "core/shading/weighted_image.h"
#include "tests/server/server_fixture.h"
#include "tests/support/child_process.h"
#ifdef MCVR_HAVE_THROTTLE
#include "bench/throttle_proxy.h"
#endif

namespace mcvr::test {
namespace {

// Mesa's software OpenGL, under a virtual X server. In the sanitizer
// build, without leak checks in the windowed client: the GL driver Mesa
// loads leaves 112 bytes when it is unloaded at exit, which LeakSanitizer
// reports from code no longer mapped and no suppression can name.
const std::string kWindowEnvironment =
#if defined(__SANITIZE_ADDRESS__)
    "ASAN_OPTIONS=\"$ASAN_OPTIONS:detect_leaks=0\" "
#endif
    "LIBGL_ALWAYS_SOFTWARE=1 xvfb-run -a -s '-screen 0 320x240x24' ";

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
    // The residual view's image is its coarse image plus the signed chunks.
    // The default: X-ray, residual=auto.
    const std::pair<const char*, const char*> views[] = {{"xray", "--mode xray --residual 0"},
                                                         {"shaded", "--mode shaded"},
                                                         {"depth", "--mode depth"},
                                                         {"residual", "--residual 2"},
                                                         {"default", ""}};
    for (const auto& [name, options] : views) {
        SCOPED_TRACE(name);
        const auto dir = out.path() / name;
        const auto shot = out.path() / (std::string(name) + "-window.png");
        const ProgramRun r =
            runProgram(kWindowEnvironment + std::string(MCVR_CLIENT_EXE),
                       "view http://127.0.0.1:" + std::to_string(port) +
                           "/api/v1/volumes/blob --cloud-samples 256K --samples 60000 --size 72x56 "
                           "--azimuth 40 " +
                           options + " --out " + dir.string() + " --window --window-screenshot " +
                           shot.string());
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

#ifdef MCVR_HAVE_THROTTLE
// Eq. 15 of the offline render of the first `samples` of `cloud` at `view`,
// three channels a pixel (gray ones repeated), as the window shows it.
std::vector<uint8_t> offlinePixels(const PointCloud& cloud, const ViewParams& view, ImageSize size,
                                   RenderMode mode) {
    const Camera camera(cloud.header().volume, view, size);
    std::vector<uint8_t> pixels;
    if (mode == RenderMode::XRay) {
        Accumulator acc(size);
        acc.add(cloud.header(), cloud.positions(), camera);
        pixels = quantize(acc);
    } else {
        const ShadingScene scene = defaultScene(mode);
        pixels = quantize(weightedImage(cloud, cloud.size(), camera, mode, scene),
                          defaultBrightness(mode, scene));
    }
    if (renderModeChannels(mode) == 3) return pixels;
    std::vector<uint8_t> rgb;
    for (const uint8_t v : pixels) rgb.insert(rgb.end(), 3, v);
    return rgb;
}

TEST_F(ClientWindow, DragTurnsTheViewAndTheStillImageIsTheOfflineRenderThere) {
    if (!client::windowSupported())
        GTEST_SKIP() << "mcvr-client was built without GLFW (-DMCVR_WINDOW=OFF or no libglfw3-dev)";
    if (!onPath("xvfb-run")) GTEST_SKIP() << "xvfb-run is not installed (Debian package xvfb)";
    if (!onPath("xdotool")) GTEST_SKIP() << "xdotool is not installed (Debian package xdotool)";
    startServer();
    for (const RenderMode mode : {RenderMode::XRay, RenderMode::Shaded}) {
        const std::string name(renderModeName(mode));
        SCOPED_TRACE(name);
        // The cloud the client asks for, built first so that the stream
        // starts at once; a 4 Mbit/s link then makes it last a few seconds,
        // while the drag takes well under one.
        const nlohmann::json ready =
            waitForCloud("/api/v1/volumes/blob/cloud?samples=1M&size=72x56&max_zoom=1" +
                         std::string(mode == RenderMode::Shaded ? "&normals=1" : ""));
        ASSERT_EQ(ready["state"], "ready");
        bench::ThrottleProxy link(port, bench::LinkShape{4e6, std::chrono::microseconds(2000)});
        const auto dir = out.path() / ("drag-" + name);
        const auto shot = out.path() / ("drag-" + name + "-window.png");
        const auto script = out.path() / ("drag-" + name + ".sh");
        // From (10, 10), eight moves of (6, 4) pixels with the button held.
        std::ofstream(script)
            << "set -e\n"
            << MCVR_CLIENT_EXE << " view http://127.0.0.1:" << link.port()
            << "/api/v1/volumes/blob --cloud-samples 1M --samples 1M --size 72x56 "
               "--azimuth 40 --elevation 10 --residual 0 --mode "
            << name << " --out " << dir.string() << " --window --window-screenshot "
            << shot.string() << " --window-frame-ms 0.2 &\n"
            << "client=$!\n"
               "window=$(xdotool search --sync --onlyvisible --name mcvr-client)\n"
               "xdotool mousemove --window $window 10 10\n"
               "sleep 0.2\n"
               "xdotool mousedown 1\n"
               "for i in 1 2 3 4 5 6 7 8; do xdotool mousemove_relative -- 6 4; "
               "sleep 0.05; done\n"
               "xdotool mouseup 1\n"
               "wait $client\n";
        const ProgramRun r = runProgram(kWindowEnvironment + "sh", script.string());
        ASSERT_EQ(r.exitCode, 0) << r.output;

        std::ifstream sessionFile(dir / "session.json");
        const nlohmann::json session = nlohmann::json::parse(sessionFile);
        ASSERT_TRUE(session.contains("window")) << session.dump();
        const nlohmann::json& w = session["window"];
        std::printf("%s window after the drag: %s\n", name.c_str(), w.dump().c_str());
        // 48 by 32 pixels of drag at the documented rate.
        const double perPixel = client::OrbitView::kDegreesPerPixel;
        EXPECT_EQ(w["azimuth"].get<double>(), 40.0 + 48 * perPixel) << r.output;
        EXPECT_EQ(w["elevation"].get<double>(), 10.0 + 32 * perPixel) << r.output;
        // The drag drew prefixes sized to its 0.2 ms frames, fewer samples
        // than were held; once still, the window drew every sample received.
        EXPECT_GE(w["drag_frames"].get<uint64_t>(), 1u);
        EXPECT_LT(w["drag_fewest_samples"].get<uint64_t>(), w["drag_held_samples"].get<uint64_t>());
        const uint64_t samples = session["samples"];
        EXPECT_EQ(w["samples"].get<uint64_t>(), samples);

        // The offline render of that prefix at the window's view, bit for
        // bit: counts for X-ray, the one-pass image for shading.
        const std::string hash = ready["hash"];
        const PointCloud cloud = readCloud(cacheDir / "clouds" / (hash + ".mcpc"), samples);
        ViewParams turned;
        turned.azimuthDeg = w["azimuth"];
        turned.elevationDeg = w["elevation"];
        const ImageSize size{72, 56};
        const std::vector<uint8_t> expected = offlinePixels(cloud, turned, size, mode);
        const ImageData<uint8_t> window = readImage8(shot.string());
        ASSERT_EQ(window.width, size.width);
        ASSERT_EQ(window.height, size.height);
        ASSERT_EQ(window.channels, 3);
        ASSERT_EQ(window.data.size(), expected.size());
        size_t differing = 0;
        for (size_t i = 0; i < expected.size(); ++i) differing += window.data[i] != expected[i];
        EXPECT_EQ(differing, 0u);
        // And the window's view is not the one final.png is of.
        const ImageData<uint8_t> final = readImage8((dir / "final.png").string());
        ASSERT_EQ(final.data.size() * 3 / size_t(final.channels), expected.size());
        size_t unlike = 0;
        for (size_t p = 0; p < size_t(size.pixels()); ++p)
            for (int c = 0; c < final.channels; ++c)
                unlike += final.data[p * size_t(final.channels) + size_t(c)] !=
                          expected[p * 3 + size_t(c)];
        EXPECT_GT(unlike, size_t(size.pixels()) / 10);
    }
}
#endif

}  // namespace
}  // namespace mcvr::test
