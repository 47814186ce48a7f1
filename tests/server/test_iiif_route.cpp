// The IIIF Image API 3.0 routes against a real server on loopback: info.json,
// and images whose region and size become the camera's zoom and pan, equal
// to the offline `mcvr-server render --zoom --pan` of the same cloud.

#include <cstdio>
#include <regex>

#include "core/image/image_io.h"
#include "tests/server/server_fixture.h"

namespace mcvr::test {
namespace {

using nlohmann::json;

constexpr int kFull = 64;  // the full image of a view, for quick renders

class Iiif : public ServerFixture {
  protected:
    void SetUp() override {
        ServerFixture::SetUp();
        renderLimits.cloudSamples = uint64_t(1) << 20;
        renderLimits.iiifSize = kFull;
    }

    HttpReply ready(const std::string& target) {
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
        HttpReply r;
        while (std::chrono::steady_clock::now() < deadline) {
            r = get(target);
            if (r.status != 503 || r.body.find("not_ready") == std::string::npos) return r;
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
        ADD_FAILURE() << target << " never ready: " << r.body;
        return r;
    }

    std::filesystem::path cloudFile(bool normals) {
        const json status = waitForCloud(
            std::string("/api/v1/volumes/blob/cloud?samples=1M&coding=plain&chunks=64K") +
            (normals ? "&normals=1" : ""));
        const auto path = scratch.path() / (normals ? "normals.mcpc" : "plain.mcpc");
        writeFile(path, get(status["url"].get<std::string>()).body);
        return path;
    }

    std::vector<uint8_t> offline(const std::string& args) {
        const auto png = scratch.path() / "offline.png";
        const std::string command =
            std::string(MCVR_SERVER_EXE) + " render " + args + " -o " + png.string() + " 2>&1";
        FILE* p = popen(command.c_str(), "r");
        std::string out;
        char buffer[4096];
        while (p && std::fgets(buffer, sizeof buffer, p)) out += buffer;
        EXPECT_EQ(p ? pclose(p) : -1, 0) << command << "\n" << out;
        return readImage8(png.string()).data;
    }

    ImageData<uint8_t> decoded(const HttpReply& r) {
        const auto path = scratch.path() / "served.png";
        writeFile(path, r.body);
        return readImage8(path.string());
    }

    TempDir scratch;
};

std::string exact(double v) {
    char text[40];
    std::snprintf(text, sizeof text, "%.17g", v);
    return text;
}

TEST_F(Iiif, InfoJsonDescribesTheView) {
    startServer();
    const HttpReply r = get("/iiif/3/blob,30,10/info.json");
    ASSERT_EQ(r.status, 200) << r.body;
    EXPECT_NE(r.header("content-type").find("application/ld+json"), std::string::npos);
    EXPECT_EQ(r.header("access-control-allow-origin"), "*");
    const json j = json::parse(r.body);
    EXPECT_EQ(j["@context"], "http://iiif.io/api/image/3/context.json");
    EXPECT_EQ(j["id"], "http://127.0.0.1/iiif/3/blob,30,10");
    EXPECT_EQ(j["type"], "ImageService3");
    EXPECT_EQ(j["protocol"], "http://iiif.io/api/image");
    EXPECT_EQ(j["profile"], "level1");
    EXPECT_EQ(j["width"], kFull);
    EXPECT_EQ(j["height"], kFull);
    EXPECT_EQ(j["sizes"].back()["width"], kFull);
    EXPECT_EQ(j["tiles"][0]["scaleFactors"][0], 1);
    const HttpReply base = get("/iiif/3/blob,30,10");
    EXPECT_EQ(base.status, 303);
    EXPECT_EQ(base.header("location"), "http://127.0.0.1/iiif/3/blob,30,10/info.json");
    EXPECT_EQ(get("/iiif/3/nosuch,0,0/info.json").status, 404);
}

struct Tile {
    std::string region, size, quality;
    double x, y, w, h;  ///< the region in full-image pixels
    int width, height;  ///< the output size IIIF 3.0 gives
};

TEST_F(Iiif, ImagesEqualTheOfflineRenderOfTheirZoomAndPan) {
    startServer();
    const std::vector<Tile> tiles = {
        {"full", "max", "default", 0, 0, 64, 64, 64, 64},
        {"16,8,32,24", "^48,", "default", 16, 8, 32, 24, 48, 36},
        {"pct:50,50,50,50", "16,16", "gray", 32, 32, 32, 32, 16, 16},
        {"0,0,20,64", ",32", "default", 0, 0, 20, 64, 10, 32},
        {"40,40,100,100", "max", "default", 40, 40, 24, 24, 24, 24},  // cut at the edge
        {"10,10,30,30", "^!60,90", "color", 10, 10, 30, 30, 60, 60},
    };
    const auto plain = cloudFile(false), normals = cloudFile(true);
    for (const Tile& t : tiles) {
        const std::string target =
            "/iiif/3/blob,30,-10/" + t.region + "/" + t.size + "/0/" + t.quality + ".png";
        SCOPED_TRACE(target);
        const HttpReply r = ready(target);
        ASSERT_EQ(r.status, 200) << r.body;
        const auto served = decoded(r);
        ASSERT_EQ(served.width, t.width);
        ASSERT_EQ(served.height, t.height);
        // The mapping iiif_request.h documents, spelled out again here.
        const double s = t.w / t.width;
        const double cx = t.x + 0.5 * t.width * s, cy = t.y + 0.5 * t.height * s;
        const double zoom = kFull / (std::min(t.width, t.height) * s);
        const double panX = (cx - 0.5 * kFull) * 2.0 / kFull;
        const double panY = (0.5 * kFull - cy) * 2.0 / kFull;
        const bool color = t.quality == "color";
        const std::string args = (color ? normals : plain).string() + " --size " +
                                 std::to_string(t.width) + "x" + std::to_string(t.height) +
                                 " --azimuth 30 --elevation -10 --zoom " + exact(zoom) + " --pan " +
                                 exact(panX) + "," + exact(panY) + " --samples " +
                                 r.header("x-samples") + (color ? " --mode shaded" : "");
        const auto want = offline(args);
        EXPECT_EQ(served.data, want) << args;
        EXPECT_GT(*std::max_element(want.begin(), want.end()), 0);
        EXPECT_EQ(served.channels, color ? 3 : 1);
    }
}

TEST_F(Iiif, NeighbouringTilesSeeDifferentPartsOfTheView) {
    startServer();
    const HttpReply left = ready("/iiif/3/blob,0,0/0,0,32,64/32,/0/default.png");
    const HttpReply right = ready("/iiif/3/blob,0,0/32,0,32,64/32,/0/default.png");
    ASSERT_EQ(left.status, 200);
    ASSERT_EQ(right.status, 200);
    EXPECT_NE(left.header("etag"), right.header("etag"));
    EXPECT_NE(decoded(left).data, decoded(right).data);
}

TEST_F(Iiif, UnsupportedRequestsAre400) {
    startServer();
    const std::vector<std::pair<std::string, std::string>> bad = {
        {"/iiif/3/blob,0,0/full/max/90/default.png", "rotation"},
        {"/iiif/3/blob,0,0/full/max/!0/default.png", "rotation"},
        {"/iiif/3/blob,0,0/full/max/0/bitonal.png", "quality"},
        {"/iiif/3/blob,0,0/full/max/0/default.gif", "format"},
        {"/iiif/3/blob,0,0/full/128,/0/default.png", "size"},  // upscaling without ^
        {"/iiif/3/blob,0,0/full/64,16/0/default.png", "distort"},
        {"/iiif/3/blob,0,0/full/0,/0/default.png", "size"},
        {"/iiif/3/blob,0,0/100,100,10,10/max/0/default.png", "region"},
        {"/iiif/3/blob,0,0/1,2,3/max/0/default.png", "region"},
        {"/iiif/3/blob,0,0/full/pct:150/0/default.png", "size"},
        {"/iiif/3/blob,0/full/max/0/default.png", "identifier"},
        {"/iiif/3/blob,east,0/full/max/0/default.png", "identifier"},
    };
    for (const auto& [target, named] : bad) {
        const HttpReply r = get(target);
        EXPECT_EQ(r.status, 400) << target << ": " << r.body;
        EXPECT_NE(r.body.find(named), std::string::npos) << target << ": " << r.body;
    }
    EXPECT_EQ(ready("/iiif/3/blob,0,0/full/^128,/0/default.png").status, 200);
    EXPECT_EQ(get("/iiif/3/nosuch,0,0/full/max/0/default.png").status, 404);
    EXPECT_EQ(get("/iiif/3/..%2Fblob,0,0/full/max/0/default.png").status, 400);
}

}  // namespace
}  // namespace mcvr::test
