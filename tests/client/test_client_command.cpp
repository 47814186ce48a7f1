// The mcvr-client executable itself: its help, its exit codes and messages
// when the server is down, and the files a view writes.

#include <cstdio>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/image/image_io.h"
#include "tests/server/server_fixture.h"
#include "tests/support/child_process.h"

namespace mcvr::test {
namespace {

using ClientRun = ProgramRun;

ClientRun runClient(const std::string& args) {
    return runProgram(MCVR_CLIENT_EXE, args);
}

nlohmann::json readJson(const std::filesystem::path& path) {
    std::ifstream in(path);
    return nlohmann::json::parse(in);
}

class ClientCommand : public ServerFixture {
  protected:
    std::string url() const {
        return "http://127.0.0.1:" + std::to_string(port) + "/api/v1/volumes/blob";
    }
    TempDir out;
};

TEST_F(ClientCommand, HelpWorks) {
    const ClientRun r = runClient("view --help");
    EXPECT_EQ(r.exitCode, 0) << r.output;
    EXPECT_NE(r.output.find("mcvr-client view http://HOST:PORT/api/v1/volumes/NAME"),
              std::string::npos)
        << r.output;
    for (const char* option : {"--method", "--kernel", "--seed", "--size", "--azimuth",
                               "--elevation", "--zoom", "--out", "--samples", "--target-error"})
        EXPECT_NE(r.output.find(option), std::string::npos) << option;
}

TEST_F(ClientCommand, ServerDownIsAClearErrorAndANonZeroExit) {
    uint16_t freePort = 0;
    {
        boost::asio::io_context io;
        boost::asio::ip::tcp::acceptor a(io, {boost::asio::ip::make_address("127.0.0.1"), 0});
        freePort = a.local_endpoint().port();
    }
    const ClientRun r = runClient("view http://127.0.0.1:" + std::to_string(freePort) +
                                  "/api/v1/volumes/blob --out " + (out.path() / "v").string());
    EXPECT_NE(r.exitCode, 0);
    EXPECT_NE(r.output.find("cannot connect to 127.0.0.1:" + std::to_string(freePort)),
              std::string::npos)
        << r.output;
    EXPECT_FALSE(std::filesystem::exists(out.path() / "v" / "session.json"));
}

TEST_F(ClientCommand, UnknownVolumeIsAClearError) {
    startServer();
    const ClientRun r =
        runClient("view http://127.0.0.1:" + std::to_string(port) + "/api/v1/volumes/nothing");
    EXPECT_NE(r.exitCode, 0);
    EXPECT_NE(r.output.find("404"), std::string::npos) << r.output;
}

TEST_F(ClientCommand, ViewWritesFramesFinalImagesAndTheSession) {
    startServer();
    const auto dir = out.path() / "view";
    const ClientRun r = runClient("view " + url() +
                                  " --residual 0 --cloud-samples 1M --size 64x48 --azimuth 30 "
                                  "--samples 300000 --out " +
                                  dir.string());
    ASSERT_EQ(r.exitCode, 0) << r.output;
    const nlohmann::json s = readJson(dir / "session.json");
    EXPECT_EQ(s["cloud"].get<std::string>().size(), 32u);
    EXPECT_EQ(s["samples"], wholeChunkEnd(uint64_t(1) << 20, 300000));    // a whole chunk
    EXPECT_GT(s["bytes"].get<uint64_t>(), s["samples"].get<uint64_t>());  // set-coded
    EXPECT_GT(s["seconds"].get<double>(), 0.0);
    EXPECT_EQ(s["reason"], "stop_rule");
    for (const char* f : {"final.png", "final.exr", "frames.csv"})
        EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
    EXPECT_NE(firstFrameFile(dir), "");
}

TEST_F(ClientCommand, ADensityMappingIsAskedOfTheServer) {
    startServer();
    writeFile(out.path() / "ramp.json", R"({"points": [[10, 0], [40, 2]]})");
    const std::string quick = " --cloud-samples 64K --samples 10000 --size 16x16 --out ";
    const ClientRun window =
        runClient("view " + url() + " --density-window 5,40" + quick + (out.path() / "w").string());
    ASSERT_EQ(window.exitCode, 0) << window.output;
    const ClientRun tf =
        runClient("view " + url() + " --tf " + (out.path() / "ramp.json").string() + quick +
                  (out.path() / "t").string());
    ASSERT_EQ(tf.exitCode, 0) << tf.output;
    const nlohmann::json w = readJson(out.path() / "w" / "session.json");
    const nlohmann::json t = readJson(out.path() / "t" / "session.json");
    EXPECT_EQ(w["density"], "window 5 .. 40") << w.dump();
    EXPECT_NE(t["density"].get<std::string>().find("ramp.json"), std::string::npos) << t.dump();
    EXPECT_NE(w["cloud"], t["cloud"]);
    const ClientRun plain = runClient("view " + url() + quick + (out.path() / "p").string());
    ASSERT_EQ(plain.exitCode, 0) << plain.output;
    EXPECT_NE(readJson(out.path() / "p" / "session.json")["cloud"], w["cloud"]);
    EXPECT_FALSE(readJson(out.path() / "p" / "session.json").contains("density"));

    const ClientRun two = runClient("view " + url() + " --density-window 5,40 --density hu" +
                                    quick + (out.path() / "x").string());
    EXPECT_NE(two.exitCode, 0);
    EXPECT_NE(two.output.find("give one of --density hu, --density-window and --tf"),
              std::string::npos)
        << two.output;
}

TEST_F(ClientCommand, AResidualViewCountsTheCoarseFrameInItsSession) {
    startServer();
    const auto dir = out.path() / "residual";
    const ClientRun r = runClient("view " + url() +
                                  " --residual 2 --cloud-samples 256K --size 64x48 --azimuth 30 "
                                  "--elevation 20 --out " +
                                  dir.string());
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_NE(r.output.find("residual     K = 2"), std::string::npos) << r.output;
    const nlohmann::json s = readJson(dir / "session.json");
    EXPECT_EQ(s["residual"], 2);
    const uint64_t coarse = s["coarse_bytes"].get<uint64_t>();
    EXPECT_GT(coarse, 72u);
    EXPECT_GT(s["bytes"].get<uint64_t>(), coarse);
    // Every byte the server says it sent, the coarse frame's too.
    EXPECT_EQ(double(s["bytes"].get<uint64_t>()), metric("mcvr_stream_bytes_sent_total"));
    EXPECT_EQ(firstFrameFile(dir), "frame_00_0.png");
    EXPECT_EQ(s["reason"], "stop_rule");

    const std::string quick =
        " --cloud-samples 64K --size 16x16 --out " + (out.path() / "x").string();
    const ClientRun three = runClient("view " + url() + " --residual 3" + quick);
    EXPECT_NE(three.exitCode, 0);
    EXPECT_NE(three.output.find("--residual 3: expected a coarse factor of 2, 4 or 8, or auto"),
              std::string::npos)
        << three.output;
    const ClientRun box = runClient("view " + url() + " --residual 2 --kernel box" + quick);
    EXPECT_NE(box.exitCode, 0);
    EXPECT_NE(box.output.find("needs the tent kernel"), std::string::npos) << box.output;
    const ClientRun shaded = runClient("view " + url() + " --residual 2 --mode shaded" + quick);
    EXPECT_NE(shaded.exitCode, 0);
    EXPECT_NE(shaded.output.find("drop --residual for --mode shaded"), std::string::npos)
        << shaded.output;
}

// Without --residual an X-ray view asks for residual=auto and a view the
// residual cloud cannot make (shaded, the box kernel) for the plain cloud;
// --residual 0 asks for the plain cloud.
TEST_F(ClientCommand, XRayViewsAskForTheResidualCloudAutoByDefault) {
    startServer();
    const auto session = [&](const std::string& options) {
        const auto dir = out.path() / std::to_string(std::hash<std::string>{}(options));
        const ClientRun r = runClient("view " + url() + " --cloud-samples 64K --samples 10000 " +
                                      "--size 16x16" + options + " --out " + dir.string());
        EXPECT_EQ(r.exitCode, 0) << options << ": " << r.output;
        return readJson(dir / "session.json");
    };
    const nlohmann::json automatic = session("");
    EXPECT_EQ(automatic.value("residual_asked", ""), "auto") << automatic.dump();
    for (const std::string plain : {" --residual 0", " --mode shaded", " --kernel box"}) {
        const nlohmann::json s = session(plain);
        EXPECT_FALSE(s.contains("residual_asked")) << plain << ": " << s.dump();
        EXPECT_FALSE(s.contains("residual")) << plain << ": " << s.dump();
    }
}

TEST_F(ClientCommand, AGuardedVolumeTakesItsTokenFromAFileOrTheEnvironment) {
    useTokens(R"({"volumes": {"blob": ["s3cret"]}})");
    startServer();
    const std::string quick = " --cloud-samples 64K --samples 10000 --size 16x16 --out ";
    const ClientRun none = runClient("view " + url() + quick + (out.path() / "a").string());
    EXPECT_NE(none.exitCode, 0);
    EXPECT_NE(none.output.find("401"), std::string::npos) << none.output;
    EXPECT_NE(none.output.find("--token-file"), std::string::npos) << none.output;

    writeFile(out.path() / "wrong", "guess\n");
    const ClientRun wrong =
        runClient("view " + url() + " --token-file " + (out.path() / "wrong").string() + quick +
                  (out.path() / "b").string());
    EXPECT_NE(wrong.exitCode, 0);
    EXPECT_NE(wrong.output.find("does not accept this token"), std::string::npos) << wrong.output;
    EXPECT_NE(wrong.output.find("404"), std::string::npos) << wrong.output;

    writeFile(out.path() / "token", "  s3cret \n");
    const ClientRun file =
        runClient("view " + url() + " --token-file " + (out.path() / "token").string() + quick +
                  (out.path() / "c").string());
    EXPECT_EQ(file.exitCode, 0) << file.output;
    EXPECT_TRUE(std::filesystem::exists(out.path() / "c" / "session.json"));

    const ClientRun env = runProgram(std::string("MCVR_TOKEN=s3cret ") + MCVR_CLIENT_EXE,
                                     "view " + url() + quick + (out.path() / "d").string());
    EXPECT_EQ(env.exitCode, 0) << env.output;

    const ClientRun missing =
        runClient("view " + url() + " --token-file " + (out.path() / "nothing").string() + quick +
                  (out.path() / "e").string());
    EXPECT_NE(missing.exitCode, 0);
    EXPECT_NE(missing.output.find("cannot read the token"), std::string::npos) << missing.output;
}

TEST_F(ClientCommand, TargetErrorStopsOnceTheImageIsGoodEnough) {
    startServer();
    const auto dir = out.path() / "target";
    const ClientRun r =
        runClient("view " + url() + " --cloud-samples 1M --size 32x32 --target-error 3 --out " +
                  dir.string());
    ASSERT_EQ(r.exitCode, 0) << r.output;
    const nlohmann::json s = readJson(dir / "session.json");
    EXPECT_LE(s["estimated_rms_gray"].get<double>(), 3.0);
    EXPECT_LT(s["samples"].get<uint64_t>(), uint64_t(1) << 20);  // not the whole cloud
}

// The client's final images against `mcvr-server render` of the same
// prefix of the cloud it streamed, with the same view: equal 8-bit pixels
// and equal floats, channel for channel.
class ClientMatchesRender : public ClientCommand,
                            public ::testing::WithParamInterface<const char*> {};

TEST_P(ClientMatchesRender, FinalImagesEqualTheOfflineRender) {
    startServer();
    const std::string view = std::string(GetParam()) + " --size 40x32 --azimuth 30 --elevation 15";
    const auto dir = out.path() / "client";
    const ClientRun c =
        runClient("view " + url() + " --residual 0 --cloud-samples 256K --samples 100000 " + view +
                  " --out " + dir.string());
    ASSERT_EQ(c.exitCode, 0) << c.output;
    const nlohmann::json s = readJson(dir / "session.json");
    const std::string hash = s["cloud"];
    const uint64_t samples = s["samples"];
    EXPECT_EQ(samples, wholeChunkEnd(256u << 10, 100000));
    const auto ref = out.path() / "ref";
    const ClientRun r = runProgram(
        MCVR_SERVER_EXE, "render " + (cacheDir / "clouds" / (hash + ".mcpc")).string() +
                             " --prefix " + std::to_string(samples) + " " + view + " -o " +
                             ref.string() + ".png --float " + ref.string() + ".exr");
    ASSERT_EQ(r.exitCode, 0) << r.output;
    const ImageData<uint8_t> a = readImage8((dir / "final.png").string());
    const ImageData<uint8_t> b = readImage8(ref.string() + ".png");
    EXPECT_EQ(a.channels, std::string(GetParam()).find("shaded") != std::string::npos ? 3 : 1);
    EXPECT_EQ(a.channels, b.channels);
    EXPECT_EQ(a.data, b.data) << "8-bit images differ";
    const ImageData<float> fa = readImageFloat((dir / "final.exr").string());
    const ImageData<float> fb = readImageFloat(ref.string() + ".exr");
    EXPECT_EQ(fa.channels, fb.channels);
    EXPECT_EQ(fa.data, fb.data) << "float images differ";
    // Not a blank image: the comparison means something.
    EXPECT_GT(*std::max_element(a.data.begin(), a.data.end()), 0);
}

INSTANTIATE_TEST_SUITE_P(Modes, ClientMatchesRender,
                         ::testing::Values("--mode xray", "--mode shaded", "--mode depth",
                                           "--mode shaded --perspective 40 --distance 2.5",
                                           "--mode xray --perspective 30 --zoom 1.5"));

}  // namespace
}  // namespace mcvr::test
