// GET /api/v1/volumes/{name}/render against a real server on loopback: the
// images equal those of the offline `mcvr-server render` of the same cloud
// and prefix (decoded pixels and EXR floats, bit for bit), the headers, the
// caches, the limits and errors, and the bearer tokens.

#include <algorithm>
#include <cstdio>
#include <future>
#include <regex>

#include "core/image/image_io.h"
#include "core/image/image_quantization.h"
#include "tests/server/error_reply.h"
#include "tests/server/render_fixture.h"

namespace mcvr::test {
namespace {

using nlohmann::json;

// Every case runs over HTTP and over HTTPS.
class Render : public RenderFixture, public ::testing::WithParamInterface<Transport> {
  protected:
    void SetUp() override {
        RenderFixture::SetUp();
        tls = GetParam() == Transport::Tls;
    }

    // Slow renders: large float images, each a new view.
    std::vector<std::future<HttpReply>> slowRenders(int n) {
        std::vector<std::future<HttpReply>> replies;
        for (int i = 0; i < n; ++i)
            replies.push_back(std::async(std::launch::async, [this, i] {
                return get(
                    "/api/v1/volumes/blob/render?width=2048&height=2048&mode=shaded"
                    "&format=exr&samples=1M&azimuth=" +
                    std::to_string(10 + i));
            }));
        return replies;
    }

    // A render the deadline cut: a 503 to retry after `retryAfter` seconds,
    // counted as such.
    void expectDeadlineRefusal(const HttpReply& r, const std::string& code,
                               const std::string& inMessage, const std::string& retryAfter) {
        expectError(r, 503, code, inMessage);
        EXPECT_EQ(r.header("retry-after"), retryAfter);
        EXPECT_GE(metric("mcvr_renders_total{outcome=\"deadline\"}"), 1);
    }

    // Polls /metrics until an image render runs while `queued` others wait;
    // false if that never happens within the time limit.
    bool seenRunningAndQueued(int queued = 1) {
        const auto limit = std::chrono::steady_clock::now() + std::chrono::seconds(60);
        while (std::chrono::steady_clock::now() < limit) {
            if (metric("mcvr_renders{state=\"running\"}") == 1 &&
                metric("mcvr_renders{state=\"queued\"}") >= queued)
                return true;
            std::this_thread::sleep_for(std::chrono::milliseconds(2));
        }
        return false;
    }
};

double printedRms(const std::string& out) {
    std::smatch m;
    const std::regex rms("rms error +([0-9.]+) gray");
    EXPECT_TRUE(std::regex_search(out, m, rms)) << out;
    return m.empty() ? -1.0 : std::stod(m[1]);
}

struct Case {
    std::string query;    ///< the render route's parameters
    std::string options;  ///< the same for `mcvr-server render`
    bool normals;
};

TEST_P(Render, ImagesEqualTheOfflineRenderOfTheSameCloudAndPrefix) {
    startServer();
    const std::vector<Case> cases = {
        {"width=64&height=48&azimuth=30&elevation=10&samples=200000",
         "--size 64x48 --azimuth 30 --elevation 10 --samples 200000", false},
        {"width=40&height=40&zoom=1.5&perspective=40&samples=300000&brightness=1/8",
         "--size 40x40 --zoom 1.5 --perspective 40 --samples 300000 --brightness 1/8", false},
        {"width=32&height=32&mode=depth&azimuth=-20&samples=100000",
         "--size 32x32 --mode depth --azimuth -20 --samples 100000", false},
        {"width=48&height=32&mode=shaded&azimuth=45&elevation=-15&samples=500000",
         "--size 48x32 --mode shaded --azimuth 45 --elevation -15 --samples 500000", true},
    };
    const auto plain = cloudFile(false), normals = cloudFile(true);
    for (const Case& c : cases) {
        SCOPED_TRACE(c.query);
        const HttpReply png = render(c.query);
        ASSERT_EQ(png.status, 200) << png.body;
        EXPECT_EQ(png.header("content-type"), "image/png");
        const HttpReply exr = render(c.query + "&format=exr");
        ASSERT_EQ(exr.status, 200) << exr.body;
        EXPECT_EQ(exr.header("content-type"), "image/x-exr");

        const auto cloud = c.normals ? normals : plain;
        const auto png8 = scratch.path() / "offline.png", exrF = scratch.path() / "offline.exr";
        const std::string out = offline(cloud.string() + " " + c.options + " -o " + png8.string() +
                                        " --float " + exrF.string());
        const auto served8 = readImage8(saved(png, "served.png").string());
        const auto want8 = readImage8(png8.string());
        EXPECT_EQ(served8.size(), want8.size());
        EXPECT_EQ(served8.channels, c.normals ? 3 : 1);
        EXPECT_EQ(served8.data, want8.data);
        const auto servedF = readImageFloat(saved(exr, "served.exr").string());
        const auto wantF = readImageFloat(exrF.string());
        EXPECT_EQ(servedF.channels, want8.channels);
        EXPECT_EQ(servedF.data, wantF.data);  // bit for bit
        // Not a vacuous comparison: the image has content.
        EXPECT_GT(*std::max_element(want8.data.begin(), want8.data.end()), 0);

        const std::string samples =
            std::regex_replace(c.query, std::regex(".*samples=(\\d+).*"), "$1");
        EXPECT_EQ(png.header("x-samples"), samples);
        EXPECT_NEAR(std::stod(png.header("x-estimated-rmse")), printedRms(out), 0.0005);
    }
}

TEST_P(Render, AutoUsesEquation17AndTheCloudBoundsIt) {
    startServer();
    const HttpReply small = render("width=16&height=16&samples=auto");
    ASSERT_EQ(small.status, 200) << small.body;
    EXPECT_EQ(small.header("x-samples"), std::to_string(samplesForOneGrayLevel({16, 16})));
    const HttpReply bright = render("width=16&height=16&brightness=1/4");  // auto is the default
    EXPECT_EQ(bright.header("x-samples"), std::to_string(samplesForOneGrayLevel({16, 16}, 0.25)));
    // 128^2 at B = 1/16 asks for 4.2M samples, more than the 1M of the cloud.
    ASSERT_GT(samplesForOneGrayLevel({128, 128}), kCloudSamples);
    const HttpReply big = render("width=128&height=128&samples=auto");
    EXPECT_EQ(big.header("x-samples"), std::to_string(kCloudSamples));
    EXPECT_GT(std::stod(big.header("x-estimated-rmse")), 1.0);  // and says so
}

TEST_P(Render, StrongEtagRevalidationAndTheImageCache) {
    startServer();
    const std::string q = "width=32&height=32&azimuth=10&samples=50000";
    const HttpReply first = render(q);
    ASSERT_EQ(first.status, 200);
    const std::string etag = first.header("etag");
    ASSERT_GE(etag.size(), 34u);
    EXPECT_EQ(etag.front(), '"');  // strong: no W/
    EXPECT_FALSE(first.header("cache-control").empty());
    const double rendered = metric("mcvr_renders_total{outcome=\"rendered\"}");

    // The same image spelled differently: same tag, served from the cache.
    const HttpReply again = render("samples=50000&azimuth=10.0&height=32&width=32");
    EXPECT_EQ(again.header("etag"), etag);
    EXPECT_EQ(again.body, first.body);
    EXPECT_EQ(metric("mcvr_renders_total{outcome=\"rendered\"}"), rendered);
    EXPECT_EQ(metric("mcvr_renders_total{outcome=\"cache_hit\"}"), 1);

    const HttpReply notModified = render(q, {{"If-None-Match", etag}});
    EXPECT_EQ(notModified.status, 304);
    EXPECT_EQ(notModified.header("etag"), etag);
    EXPECT_TRUE(notModified.body.empty());
    EXPECT_EQ(metric("mcvr_renders_total{outcome=\"not_modified\"}"), 1);

    // Another view, another tag.
    const HttpReply other = render("width=32&height=32&azimuth=11&samples=50000");
    EXPECT_NE(other.header("etag"), etag);
    EXPECT_EQ(render(q, {{"If-None-Match", other.header("etag")}}).status, 200);
    EXPECT_GT(metric("mcvr_render_seconds_count"), 0);
}

TEST_P(Render, TheImageCacheIsBoundedByBytes) {
    const std::string a = "width=32&height=32&azimuth=1&samples=20000";
    const std::string b = "width=32&height=32&azimuth=2&samples=20000";
    startServer();
    const size_t sizeA = render(a).body.size(), sizeB = render(b).body.size();
    const size_t key = render(a).header("etag").size();
    ASSERT_GT(sizeA, 100u);
    ASSERT_GT(sizeB, 100u);
    server->stop();
    // Room for either image, not for both.
    renderLimits.imageCacheBytes = std::max(sizeA, sizeB) + key + std::min(sizeA, sizeB) / 2;
    startServer();
    render(a);
    render(b);  // evicts a
    render(a);  // rendered again, evicts b
    EXPECT_EQ(metric("mcvr_renders_total{outcome=\"cache_hit\"}"), 0);
    EXPECT_EQ(metric("mcvr_renders_total{outcome=\"rendered\"}"), 3);
    render(a);
    EXPECT_EQ(metric("mcvr_renders_total{outcome=\"cache_hit\"}"), 1);
}

TEST_P(Render, FormatFollowsAcceptWhenNotGiven) {
    startServer();
    const std::string q = "width=16&height=16&samples=10000";
    EXPECT_EQ(render(q, {{"Accept", "image/x-exr"}}).header("content-type"), "image/x-exr");
    EXPECT_EQ(render(q, {{"Accept", "image/png;q=0.5, image/jpeg"}}).header("content-type"),
              "image/jpeg");
    EXPECT_EQ(render(q, {{"Accept", "text/html, */*;q=0.1"}}).header("content-type"), "image/png");
    EXPECT_EQ(render(q + "&format=exr", {{"Accept", "image/png"}}).header("content-type"),
              "image/x-exr");
    expectError(render(q, {{"Accept", "text/html"}}), 406, "not_acceptable", "Accept");
    const HttpReply jpeg = render(q + "&format=jpg");
    EXPECT_EQ(jpeg.header("content-type"), "image/jpeg");
    EXPECT_EQ(readImage8(saved(jpeg, "served.jpg").string()).width, 16);
}

TEST_P(Render, BadParametersAreNamed) {
    renderLimits.maxPixels = 512 * 512;  // the default size
    startServer();
    const std::vector<std::pair<std::string, std::string>> bad = {
        {"width=100000", "'width'"},
        {"width=0", "'width'"},
        {"height=abc", "'height'"},
        {"width=1000&height=1000", "--render-max-pixels"},
        {"mode=sepia", "'mode'"},
        {"method=magic", "'method'"},
        {"format=gif", "'format'"},
        {"zoom=0", "'zoom'"},
        {"azimuth=nan", "'azimuth'"},
        {"perspective=180", "'perspective'"},
        {"brightness=-1", "'brightness'"},
        {"samples=0", "'samples'"},
        {"samples=2M", "--render-cloud-samples"},
        {"colour=red", "'colour'"},
        {"width=10&width=20", "width"},
    };
    for (const auto& [query, named] : bad) {
        SCOPED_TRACE(query);
        expectError(render(query), 400, "bad_parameter", named);
    }
    expectError(render("width=8", {}, "nosuch"), 404, "not_found", "nosuch");
}

TEST_P(Render, NoPathOutsideTheDataFolderIsReachable) {
    TempDir outside;
    writeNrrdVolume(outside.path(), "secret", 4);
    std::filesystem::create_symlink(outside / "secret.nhdr", dataDir / "linked.nhdr");
    startServer();
    for (const std::string target :
         {"/api/v1/volumes/../render", "/api/v1/volumes/..%2F..%2Fsecret/render",
          "/api/v1/volumes/%2e%2e/render", "/api/v1/volumes/%2Ftmp%2Fsecret/render",
          "/api/v1/volumes/a%5C..%5Csecret/render"}) {
        const HttpReply r = get(target + "?width=8&height=8");
        EXPECT_EQ(r.status, 400) << target << ": " << r.body;
    }
    expectError(render("width=8&height=8", {}, "linked"), 404, "not_found");
    expectError(render("width=8&height=8", {}, "secret"), 404, "not_found");
}

TEST_P(Render, AFullRenderQueueAnswers503WithRetryAfter) {
    renderLimits.concurrency = 1;
    renderLimits.queueLimit = 0;
    ioThreads = 8;
    startServer();
    ASSERT_EQ(render("width=8&height=8&mode=shaded&samples=10").status, 200);  // clouds ready
    // Slow renders (large float images) sent at once: one runs, the others
    // find the line full.
    auto replies = slowRenders(6);
    int ok = 0, busy = 0;
    for (auto& f : replies) {
        const HttpReply r = f.get();
        if (r.status == 200) ++ok;
        if (r.status == 503) {
            expectError(r, 503, "busy", "queue");
            EXPECT_EQ(r.header("retry-after"), "1");
            ++busy;
        }
    }
    EXPECT_GE(ok, 1);
    EXPECT_GE(busy, 1);
    EXPECT_EQ(ok + busy, 6);
    EXPECT_EQ(metric("mcvr_renders_total{outcome=\"rejected\"}"), busy);
}

TEST_P(Render, RendersNeverHoldANetworkThread) {
    // One network thread, one render at a time: if a render ran on the
    // network thread, /metrics could not be answered while it ran.
    ioThreads = 1;
    renderLimits.concurrency = 1;
    renderLimits.queueLimit = 8;
    renderLimits.deadline = std::chrono::minutes(5);  // the fourth waits for three renders
    startServer();
    ASSERT_EQ(render("width=8&height=8&mode=shaded&samples=10").status, 200);  // clouds ready
    auto replies = slowRenders(3);
    EXPECT_TRUE(seenRunningAndQueued());
    EXPECT_EQ(get("/healthz").status, 200);
    for (auto& f : replies) {
        const HttpReply r = f.get();
        EXPECT_EQ(r.status, 200) << r.body;
        EXPECT_FALSE(r.header("x-samples").empty());
    }
    EXPECT_EQ(metric("mcvr_renders{state=\"running\"}"), 0);
    EXPECT_EQ(metric("mcvr_renders{state=\"queued\"}"), 0);
}

TEST_P(Render, StoppingFinishesTheRunningRenderAndRefusesTheQueuedOnes) {
    renderLimits.concurrency = 1;
    renderLimits.queueLimit = 8;
    renderLimits.deadline = std::chrono::minutes(5);
    startServer();
    ASSERT_EQ(render("width=8&height=8&mode=shaded&samples=10").status, 200);
    auto replies = slowRenders(3);
    // All three in before the stop: one running, two waiting.
    ASSERT_TRUE(seenRunningAndQueued(2));
    server->stop();
    int ok = 0, refused = 0;
    for (auto& f : replies) {
        const HttpReply r = f.get();
        if (r.status == 200) ++ok;
        if (r.status == 503) {
            expectError(r, 503, "shutting_down", "shutting down");
            ++refused;
        }
    }
    // Every request got an answer: the running render's image, the others
    // a 503 they can retry, none a connection cut without a response.
    EXPECT_GE(ok, 1);
    EXPECT_GE(refused, 1);
    EXPECT_EQ(ok + refused, 3);
}

TEST_P(Render, APassedDeadlineAnswers503) {
    renderLimits.deadline = std::chrono::milliseconds(1);
    startServer();
    // Loading the cloud alone takes longer than the deadline.
    expectDeadlineRefusal(render("width=64&height=64&samples=1M"), "deadline_exceeded", "deadline",
                          "1");
}

TEST_P(Render, TheFirstRequestForAnUnbuiltCloudWaitsForTheBuildAndGetsTheImage) {
    startServer();
    const HttpReply r = get("/api/v1/volumes/blob/render?width=32&height=32&samples=64K");
    EXPECT_EQ(r.status, 200) << r.body;
    EXPECT_EQ(r.header("x-samples"), "65536");
    EXPECT_EQ(metric("mcvr_render_build_waits_total"), 1);
}

TEST_P(Render, RequestsWaitingForOneCloudShareItsBuild) {
    startServer();
    std::vector<std::future<HttpReply>> replies;
    for (int i = 0; i < 4; ++i)
        replies.push_back(std::async(std::launch::async, [this, i] {
            return get(
                "/api/v1/volumes/blob/render?width=32&height=32&samples=64K"
                "&azimuth=" +
                std::to_string(10 * i));
        }));
    for (auto& f : replies) EXPECT_EQ(f.get().status, 200);
    EXPECT_EQ(logCount("\"event\":\"job_start\""), 1u);
}

TEST_P(Render, ABuildLongerThanTheDeadlineAnswers503NotReady) {
    renderLimits.cloudSamples = uint64_t(8) << 20;  // a build of seconds, not milliseconds
    renderLimits.deadline = std::chrono::milliseconds(30);
    startServer();
    expectDeadlineRefusal(get("/api/v1/volumes/blob/render?width=32&height=32&samples=64K"),
                          "not_ready", "--render-deadline", "2");
}

TEST_P(Render, BearerTokensGuardTheVolumesNamedInTheFile) {
    useTokens(R"({"volumes": {"blob": ["s3cret", "other"]}})");
    startServer();
    const std::string q = "width=8&height=8&samples=1000";
    const HttpReply none = render(q);
    expectError(none, 401, "unauthorized", "bearer");
    EXPECT_EQ(none.header("www-authenticate"), "Bearer realm=\"mcvr\"");
    expectError(render(q, {{"Authorization", "Basic czNjcmV0"}}), 401, "unauthorized");
    expectError(render(q, {{"Authorization", "Bearer wrong"}}), 404, "not_found");
    expectError(render(q, {{"Authorization", "Bearer s3cre"}}), 404, "not_found");
    // Refused before the parameters are looked at.
    expectError(render("width=100000", {{"Authorization", "Bearer wrong"}}), 404, "not_found");
    const HttpReply opened = render(q, {{"Authorization", "Bearer s3cret"}});
    EXPECT_EQ(opened.status, 200);
    // Its token holder's alone: no shared cache may keep it for others.
    EXPECT_EQ(opened.header("cache-control"), "private, max-age=3600");
    const HttpReply again =
        render(q, {{"Authorization", "Bearer s3cret"}, {"If-None-Match", opened.header("etag")}});
    EXPECT_EQ(again.status, 304);
    EXPECT_EQ(again.header("cache-control"), "private, max-age=3600");
    EXPECT_EQ(render(q, {{"Authorization", "Bearer other"}}).status, 200);
    const HttpReply open = render(q, {}, "cube");  // not in the file: open
    EXPECT_EQ(open.status, 200);
    EXPECT_EQ(open.header("cache-control"), "public, max-age=3600");
}

// Not only the images: a guarded volume's metadata, cloud and stream routes
// refuse as /render does, and the list shows it only with a token.
TEST_P(Render, BearerTokensGuardEveryRouteOfTheVolume) {
    useTokens(R"({"volumes": {"blob": ["s3cret"]}})");
    startServer();
    const HeaderList right = {{"Authorization", "Bearer s3cret"}};
    const HeaderList wrong = {{"Authorization", "Bearer nope"}};
    const auto names = [&](const HeaderList& headers) {
        const json list = json::parse(get("/api/v1/volumes", headers).body);
        std::vector<std::string> out;
        for (const auto& v : list["volumes"]) out.push_back(v["name"]);
        return out;
    };
    EXPECT_EQ(names({}), std::vector<std::string>({"cube"}));
    EXPECT_EQ(names(wrong), std::vector<std::string>({"cube"}));
    EXPECT_EQ(names(right), std::vector<std::string>({"blob", "cube"}));

    for (const std::string target :
         {"/api/v1/volumes/blob", "/api/v1/volumes/blob/cloud?samples=1000&build=0"}) {
        SCOPED_TRACE(target);
        expectError(get(target), 401, "unauthorized", "bearer");
        expectError(get(target, wrong), 404, "not_found");
        EXPECT_EQ(get(target, right).status, 200);
    }
    EXPECT_EQ(get("/api/v1/volumes/cube").status, 200);

    // A WebSocket upgrade without the token is not taken: the route refuses it.
    const HeaderList upgrade = {{"Connection", "Upgrade"},
                                {"Upgrade", "websocket"},
                                {"Sec-WebSocket-Version", "13"},
                                {"Sec-WebSocket-Key", "dGhlIHNhbXBsZSBub25jZQ=="}};
    expectError(get("/api/v1/volumes/blob/stream", upgrade), 401, "unauthorized");
    HeaderList wrongUpgrade = upgrade;
    wrongUpgrade.push_back(wrong.front());
    expectError(get("/api/v1/volumes/blob/stream", wrongUpgrade), 404, "not_found");
    HeaderList rightUpgrade = upgrade;
    rightUpgrade.push_back(right.front());
    EXPECT_EQ(get("/api/v1/volumes/blob/stream", rightUpgrade).status, 101);
}

// A refusal tells nothing of a guarded volume, not even that it exists: it
// is the answer a name the data folder does not hold gets, byte for byte.
TEST_P(Render, AGuardedVolumeIsRefusedAsAnAbsentOneIs) {
    useTokens(R"({"volumes": {"blob": ["s3cret"]}})");
    startServer();
    const HeaderList wrong = {{"Authorization", "Bearer nope"}};
    for (const std::string route : {"", "/cloud?samples=1000", "/render?width=8&height=8"}) {
        SCOPED_TRACE(route);
        for (const HeaderList& headers : {HeaderList{}, wrong}) {
            const HttpReply guarded = get("/api/v1/volumes/blob" + route, headers);
            const HttpReply absent = get("/api/v1/volumes/blub" + route, headers);
            EXPECT_EQ(guarded.status, headers.empty() ? 401 : 404);
            EXPECT_EQ(absent.status, guarded.status);
            std::string body = guarded.body;
            body.replace(body.find("'blob'"), 6, "'blub'");
            EXPECT_EQ(absent.body, body);
            EXPECT_EQ(absent.header("www-authenticate"), guarded.header("www-authenticate"));
        }
    }
}

TEST_P(Render, AMalformedTokensFileStopsTheServer) {
    useTokens(R"({"volumes": {"blob": "s3cret"}})");
    EXPECT_THROW(startServer(), Error);
}

INSTANTIATE_TEST_SUITE_P(Transports, Render, ::testing::Values(Transport::Plain, Transport::Tls),
                         transportName);

}  // namespace
}  // namespace mcvr::test
