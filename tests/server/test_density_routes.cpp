// Density mappings through the server: a CT in Hounsfield units, refused
// as densities, is viewed through density=hu, a window or a transfer
// function of the data folder, in the cloud and image queries; the mapped
// cloud names its mapping and renders as the offline renderer renders it.

#include <cmath>

#include "core/cloud/cloud_reader.h"
#include "core/image/image_io.h"
#include "tests/server/error_reply.h"
#include "tests/server/render_fixture.h"

namespace mcvr::test {
namespace {

using nlohmann::json;

// NAME.nhdr/.raw, int16 Hounsfield units: air around a ball of soft
// tissue (40 HU) with a bone core (700 HU).
void writeHounsfieldVolume(const std::filesystem::path& dir, const std::string& name, int n) {
    std::vector<double> v;
    const double c = (n - 1) / 2.0;
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                const double r =
                    std::sqrt((i - c) * (i - c) + (j - c) * (j - c) + (k - c) * (k - c));
                v.push_back(r < n / 6.0 ? 700.0 : r < n / 2.5 ? 40.0 : -1000.0);
            }
    writeFile(dir / (name + ".raw"), encodeSamples(v, ScalarType::Int16));
    const std::string s = std::to_string(n);
    writeFile(dir / (name + ".nhdr"),
              "NRRD0004\ntype: short\ndimension: 3\nsizes: " + s + " " + s + " " + s +
                  "\nspacings: 1 1 1\nendian: little\nencoding: raw\ndata file: " + name +
                  ".raw\n");
}

class Density : public RenderFixture {
  protected:
    void SetUp() override {
        RenderFixture::SetUp();
        writeHounsfieldVolume(dataDir, "ct", 16);
        writeFile(dataDir / "bone-only.tf.json",
                  R"({"description": "bone", "points": [[200, 0], [1000, 1]]})");
    }
};

TEST_F(Density, HounsfieldUnitsAreRefusedAsDensitiesWithTheRemedy) {
    startServer();
    const HttpReply r = render("width=16&height=16&samples=1000", {}, "ct");
    expectError(r, 500, "build_failed", "density=hu");
}

TEST_F(Density, AMappedCloudNamesItsMappingAndRendersAsOffline) {
    startServer();
    // The image route's own cloud layout, so that its images can be compared.
    const std::string query = "/api/v1/volumes/ct/cloud?samples=" + std::to_string(kCloudSamples) +
                              "&coding=plain&chunks=64K";
    const json hu = waitForCloud(query + "&density=hu");
    ASSERT_EQ(hu["state"], "ready") << hu.dump();
    EXPECT_NE(hu["density"].get<std::string>().find("hu"), std::string::npos) << hu.dump();
    const json bone = waitForCloud(query + "&window=bone");
    ASSERT_EQ(bone["state"], "ready") << bone.dump();
    EXPECT_NE(hu["hash"], bone["hash"]);
    // The same mapping spelled another way is the same cloud.
    EXPECT_EQ(waitForCloud(query + "&window=-500,1300")["hash"], bone["hash"]);

    const HttpReply bytes = get(hu["url"].get<std::string>());
    ASSERT_EQ(bytes.status, 200);
    const auto path = scratch.path() / "hu.mcpc";
    writeFile(path, bytes.body);
    const CloudHeader header = CloudReader(path).header();
    EXPECT_EQ(header.volume.density.transfer, DensityTransfer::Hounsfield);
    EXPECT_EQ(header.volume.density.muWater, kMuWater);
    EXPECT_EQ(header.contentHash(), hu["hash"]);

    // The image route draws from that cloud: its image is the offline one.
    const HttpReply served = render(
        "width=24&height=24&azimuth=30&samples=100000&density=hu&"
        "format=exr",
        {}, "ct");
    ASSERT_EQ(served.status, 200) << served.body;
    const auto offlineExr = scratch.path() / "offline.exr";
    offline(path.string() + " --size 24x24 --azimuth 30 --samples 100000 -o " +
            (scratch.path() / "offline.png").string() + " --float " + offlineExr.string());
    const auto image = readImageFloat(saved(served, "served.exr").string());
    EXPECT_EQ(image.data, readImageFloat(offlineExr.string()).data);
    EXPECT_GT(*std::max_element(image.data.begin(), image.data.end()), 0.0f);
}

TEST_F(Density, WindowsAndTransferFunctionsChangeTheImage) {
    startServer();
    const std::string view = "width=24&height=24&samples=100000&format=exr";
    const HttpReply soft = render(view + "&window=soft-tissue", {}, "ct");
    const HttpReply boneWindow = render(view + "&window=bone", {}, "ct");
    const HttpReply tf = render(view + "&tf=bone-only", {}, "ct");
    for (const HttpReply* r : {&soft, &boneWindow, &tf}) ASSERT_EQ(r->status, 200) << r->body;
    EXPECT_NE(soft.header("etag"), boneWindow.header("etag"));
    EXPECT_NE(boneWindow.header("etag"), tf.header("etag"));
    // Soft tissue lies in both windows, but the transfer function gives
    // only bone a density: its image has nothing at the ball's rim.
    const auto rimShare = [&](const HttpReply& r, const std::string& name) {
        const auto img = readImageFloat(saved(r, name).string());
        double rim = 0, all = 0;
        for (int y = 0; y < 24; ++y)
            for (int x = 0; x < 24; ++x) {
                const double d = std::hypot(x - 11.5, y - 11.5), v = img.data[y * 24 + x];
                all += v;
                if (d > 4.0) rim += v;
            }
        return rim / all;
    };
    const double softRim = rimShare(soft, "soft.exr"), boneRim = rimShare(boneWindow, "bone.exr");
    EXPECT_GT(softRim, 0.05);
    EXPECT_GT(boneRim, 0.05);
    EXPECT_LT(rimShare(tf, "tf.exr"), 0.1 * std::min(softRim, boneRim));
}

TEST_F(Density, BadMappingsAreNamedParameters) {
    startServer();
    const std::string route = "/api/v1/volumes/ct/render?width=8&height=8&";
    expectError(get(route + "tf=nothing"), 400, "bad_parameter", "no transfer function 'nothing'");
    expectError(get(route + "tf=..%2Fsecret"), 400, "bad_parameter",
                "not a transfer function name");
    std::filesystem::create_symlink("/etc/hostname", dataDir / "outside.tf.json");
    expectError(get(route + "tf=outside"), 400, "bad_parameter", "no transfer function");
    writeFile(dataDir / "deep.tf.json", std::string(100000, '[') + std::string(100000, ']'));
    expectError(get(route + "tf=deep"), 400, "bad_parameter", "nests too deeply");
    expectError(get(route + "window=bone&density=hu"), 400, "bad_parameter", "give one of");
    expectError(get("/api/v1/volumes/ct/cloud?window=2000,1000"), 400, "bad_parameter", "window");
    // No message shows where the server keeps its files.
    const HttpReply r = get(route + "tf=deep");
    EXPECT_EQ(r.body.find(dataDir.string()), std::string::npos) << r.body;
}

}  // namespace
}  // namespace mcvr::test
