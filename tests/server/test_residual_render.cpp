// The image routes with residual clouds, against a real server on loopback:
// `residual=K|auto` images equal the offline `render` of the same residual
// cloud bit for bit, are unbiased against the exact image of the volume,
// carry the residual's error and their own ETag; bad values and modes the
// coarse part cannot weight are refused; `--render-residual` makes IIIF's
// gray images residual and leaves its colour ones plain.

#include <algorithm>
#include <cstdio>
#include <regex>

#include "core/cloud/cloud_reader.h"
#include "core/image/image_io.h"
#include "core/image/image_metrics.h"
#include "core/image/image_quantization.h"
#include "core/reference/reference_image.h"
#include "core/render/coarse_projection.h"
#include "core/render/residual_film.h"
#include "core/volume_io/open_volume.h"
#include "tests/server/error_reply.h"
#include "tests/server/render_fixture.h"
#include "tests/support/block_bias.h"

namespace mcvr::test {
namespace {

using nlohmann::json;

class ResidualRender : public RenderFixture {
  protected:
    /// The offline render of `cloud` with `options` into offline.png and
    /// offline.exr; its standard output.
    std::string offlineFiles(const std::filesystem::path& cloud, const std::string& options) {
        return offline(cloud.string() + " " + options + " -o " +
                       (scratch.path() / "offline.png").string() + " --float " +
                       (scratch.path() / "offline.exr").string());
    }

    /// The reply to `target` once it is no 503 (its cloud is built).
    HttpReply untilBuilt(const std::string& target) {
        HttpReply r;
        for (int tries = 0; tries < 3000; ++tries) {
            r = get(target);
            if (r.status != 503) break;
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
        return r;
    }
};

std::string printed(const std::string& out, const std::string& pattern) {
    std::smatch m;
    EXPECT_TRUE(std::regex_search(out, m, std::regex(pattern))) << out;
    return m.empty() ? "" : m[1].str();
}

TEST_F(ResidualRender, ImagesEqualTheOfflineRenderOfTheSameResidualCloud) {
    startServer();
    const std::string query = "width=40&height=32&azimuth=30&elevation=10&residual=2";
    for (const std::string samples : {"150000", "auto"}) {
        SCOPED_TRACE(samples);
        const HttpReply png = render(query + "&samples=" + samples);
        ASSERT_EQ(png.status, 200) << png.body;
        const HttpReply exr = render(query + "&samples=" + samples + "&format=exr");
        ASSERT_EQ(exr.status, 200) << exr.body;
        const auto cloud = residualCloudFile("2");
        const std::string out = offlineFiles(
            cloud, "--size 40x32 --azimuth 30 --elevation 10 --samples " + png.header("x-samples"));
        const auto want8 = readImage8((scratch.path() / "offline.png").string());
        EXPECT_EQ(readImage8(saved(png, "served.png").string()).data, want8.data);
        EXPECT_GT(*std::max_element(want8.data.begin(), want8.data.end()), 0);
        EXPECT_EQ(readImageFloat(saved(exr, "served.exr").string()).data,
                  readImageFloat((scratch.path() / "offline.exr").string()).data);
        if (samples != "auto") {
            EXPECT_EQ(png.header("x-samples"), samples);
        }
        EXPECT_NEAR(std::stod(png.header("x-estimated-rmse")),
                    std::stod(printed(out, "rms error +([0-9.]+) gray")), 0.0005);
    }
}

// Eq. 17's residual analogue, (D/F)^2 of the plain count, but never short
// of the first sample of each sign, without which the image is biased.
TEST_F(ResidualRender, AutoTakesTheResidualAnalogueOfEquation17) {
    startServer();
    const HttpReply big = render("width=128&height=128&residual=4");
    ASSERT_EQ(big.status, 200) << big.body;
    const CloudHeader header = CloudReader(residualCloudFile("4")).header();
    ASSERT_TRUE(header.residual.has_value());
    const double share = header.residual->residualMass() / header.residual->densityMass;
    ASSERT_LT(share, 1.0);
    const double plain = double(samplesForOneGrayLevel({128, 128}));
    const double wanted = std::min(std::ceil(plain * share * share), double(header.sampleCount));
    ASSERT_GT(wanted, double(header.chunkSamples));
    EXPECT_NEAR(std::stod(big.header("x-samples")), wanted, 1.0);
    EXPECT_NE(big.header("x-estimated-rmse"), "inf");
    const HttpReply small = render("width=8&height=8&residual=4");
    ASSERT_EQ(small.status, 200) << small.body;
    EXPECT_GT(std::stoull(small.header("x-samples")), uint64_t(header.chunkSamples));
    EXPECT_NE(small.header("x-estimated-rmse"), "inf");
}

// Block bias |z| < 4 on 16x16 blocks and the served error estimate within
// 10 % of the measured error, against the reference integrator's image of
// the embedded engine (whose coarse projection is exact to a tenth of a
// gray level); the standard errors per pixel come from the same image made
// from the downloaded cloud, which the test above shows equal to the served.
TEST_F(ResidualRender, TheServedImageIsUnbiasedAndKnowsItsError) {
    for (const char* file : {"engine.nhdr", "engine_256x256x128_uint8.raw.gz"})
        std::filesystem::copy_file(std::filesystem::path(MCVR_SOURCE_DIR) / "data" / file,
                                   dataDir / file);
    startServer();
    const ImageSize size{256, 256};
    const std::string query =
        "width=256&height=256&azimuth=30&elevation=20&residual=2&samples=131072&format=exr";
    const HttpReply exr = render(query, {}, "engine");
    ASSERT_EQ(exr.status, 200) << exr.body;
    const std::vector<float> served = readImageFloat(saved(exr, "served.exr").string()).data;

    const auto file = residualCloudFile("2", "engine");
    const PointCloud cloud = readCloud(file, 131072);
    const CloudReader reader(file);
    ViewParams view;
    view.azimuthDeg = 30;
    view.elevationDeg = 20;
    const Camera camera(cloud.header().volume, view, size);
    FilmSettings filmSettings;
    filmSettings.size = size;
    ResidualFilm film(cloud.header(), filmSettings,
                      coarseProjection(*reader.coarse(), cloud.header(), camera));
    film.addSamples(cloud, 0, cloud.size(), camera);
    ASSERT_EQ(film.intensity(), served);

    auto source = openVolume(dataDir / "engine.nhdr");
    const auto exact = referenceImage(*readAll(*source), KernelType::Tent, camera).intensity;
    const std::vector<double> se = film.standardErrors();
    const auto blocks = blockZScores(served, exact, se, size);
    ASSERT_GE(blocks.size(), 100u);
    for (const BlockZ& b : blocks) EXPECT_LT(std::abs(b.z), 4.0) << b.x << "," << b.y;
    const double measured = rmsDifferenceGray(served, exact, size);
    const double estimated = std::stod(exr.header("x-estimated-rmse"));
    EXPECT_NEAR(measured / estimated, 1.0, 0.1) << measured << " vs " << estimated;
    std::printf("engine 256^2 K = 2, 131072 samples: %.3f gray measured, %.3f estimated\n",
                measured, estimated);
}

TEST_F(ResidualRender, EtagsNameTheCloudAndZeroIsThePlainCloud) {
    startServer();
    const std::string q = "width=32&height=32&azimuth=10&samples=50000";
    const HttpReply plain = render(q), zero = render(q + "&residual=0"),
                    residual = render(q + "&residual=2");
    ASSERT_EQ(plain.status, 200);
    ASSERT_EQ(residual.status, 200) << residual.body;
    EXPECT_EQ(zero.header("etag"), plain.header("etag"));
    EXPECT_EQ(zero.body, plain.body);
    EXPECT_NE(residual.header("etag"), plain.header("etag"));
    EXPECT_NE(residual.body, plain.body);
    const HttpReply again = render(q + "&residual=2", {{"If-None-Match", residual.header("etag")}});
    EXPECT_EQ(again.status, 304);
    const HttpReply other = render(q + "&residual=4", {{"If-None-Match", residual.header("etag")}});
    EXPECT_EQ(other.status, 200);
}

TEST_F(ResidualRender, BadValuesAndModesTheCoarsePartCannotWeightAreRefused) {
    startServer();
    for (const std::string bad : {"1", "3", "16", "plain", "-1", ""}) {
        SCOPED_TRACE(bad);
        expectError(get("/api/v1/volumes/blob/render?width=8&height=8&residual=" + bad), 400,
                    "bad_parameter", "expected 0 (the plain cloud), 2, 4 or 8");
    }
    for (const std::string mode : {"shaded", "depth"})
        expectError(get("/api/v1/volumes/blob/render?width=8&height=8&residual=auto&mode=" + mode),
                    400, "bad_parameter", "residual=0 for this mode");
    expectError(get("/api/v1/volumes/blob/render/stream?width=8&residual=5"), 400, "bad_parameter",
                "'residual'");
}

TEST_F(ResidualRender, TheServersDefaultMakesIiifGrayImagesResidual) {
    renderLimits.residual = 2;
    startServer();
    const HttpReply r = render("width=8&height=8&samples=1000");  // the cloud is ready
    ASSERT_EQ(r.status, 200) << r.body;
    const HttpReply gray = untilBuilt("/iiif/3/blob,30,10/full/64,/0/default.png");
    ASSERT_EQ(gray.status, 200) << gray.body;
    offlineFiles(residualCloudFile("2"), "--size 64x64 --azimuth 30 --elevation 10 --samples auto");
    EXPECT_EQ(readImage8(saved(gray, "iiif.png").string()).data,
              readImage8((scratch.path() / "offline.png").string()).data);
    // Colour is shaded: drawn from the plain cloud with normals, as before.
    const HttpReply color = untilBuilt("/iiif/3/blob,30,10/full/16,/0/color.png");
    EXPECT_EQ(color.status, 200) << color.body;
    // A query naming the plain cloud still gets it.
    const HttpReply plain = render("width=16&height=16&samples=1000&residual=0");
    const HttpReply byDefault = render("width=16&height=16&samples=1000");
    ASSERT_EQ(plain.status, 200);
    EXPECT_NE(plain.header("etag"), byDefault.header("etag"));
}

}  // namespace
}  // namespace mcvr::test
