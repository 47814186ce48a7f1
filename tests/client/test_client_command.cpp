// The mcvr-client executable itself: its help, its exit codes and messages
// when the server is down, and the files a view writes.

#include <sys/wait.h>

#include <cstdio>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/server/server_fixture.h"

namespace mcvr::test {
namespace {

struct ClientRun {
    int exitCode = -1;
    std::string output;  ///< standard output and error
};

ClientRun runClient(const std::string& args) {
    ClientRun r;
    FILE* p = popen((std::string(MCVR_CLIENT_EXE) + " " + args + " 2>&1").c_str(), "r");
    if (!p) return r;
    char buffer[4096];
    size_t n = 0;
    while ((n = std::fread(buffer, 1, sizeof buffer, p)) > 0) r.output.append(buffer, n);
    const int status = pclose(p);
    r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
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
                                  " --cloud-samples 1M --size 64x48 --azimuth 30 --samples 300000 "
                                  "--out " +
                                  dir.string());
    ASSERT_EQ(r.exitCode, 0) << r.output;
    const nlohmann::json s = readJson(dir / "session.json");
    EXPECT_EQ(s["cloud"].get<std::string>().size(), 32u);
    EXPECT_EQ(s["samples"], 5 * 65536);  // the budget rounded up to a whole chunk
    EXPECT_GT(s["bytes"].get<uint64_t>(), 5u * 65536u * 6u);
    EXPECT_GT(s["seconds"].get<double>(), 0.0);
    EXPECT_EQ(s["reason"], "stop_rule");
    for (const char* f : {"final.png", "final.exr", "frames.csv", "frame_00_65536.png"})
        EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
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

}  // namespace
}  // namespace mcvr::test
