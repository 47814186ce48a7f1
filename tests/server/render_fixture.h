#pragma once
// A server fixture for the image routes: a small render cloud, requests
// that poll through 503 not_ready while the cloud is built, the cloud the
// server renders from as a file, and the offline `mcvr-server render` to
// compare with.

#include <cstdio>
#include <filesystem>
#include <string>

#include "tests/server/server_fixture.h"

namespace mcvr::test {

inline constexpr uint64_t kCloudSamples = uint64_t(1) << 20;

class RenderFixture : public ServerFixture {
  protected:
    void SetUp() override {
        ServerFixture::SetUp();
        renderLimits.cloudSamples = kCloudSamples;
    }

    /// The reply once the cloud is ready: 503 not_ready is polled again.
    HttpReply render(const std::string& query, const HeaderList& headers = {},
                     const std::string& volume = "blob") {
        const std::string target = "/api/v1/volumes/" + volume + "/render?" + query;
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
        HttpReply r;
        while (std::chrono::steady_clock::now() < deadline) {
            r = get(target, headers);
            if (r.status != 503 || r.body.find("not_ready") == std::string::npos) return r;
            EXPECT_FALSE(r.header("retry-after").empty());
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
        ADD_FAILURE() << target << " never ready: " << r.body;
        return r;
    }

    /// The cloud the server renders from, downloaded into a file.
    std::filesystem::path cloudFile(bool normals) {
        return downloadedCloud(normals ? "&normals=1" : "", normals ? "normals" : "plain");
    }

    /// The residual cloud of `residual=` (2, 4, 8 or auto) the server
    /// renders X-ray images from, downloaded into a file.
    std::filesystem::path residualCloudFile(const std::string& residual,
                                            const std::string& volume = "blob") {
        return downloadedCloud("&residual=" + residual, volume + "-residual" + residual, volume);
    }

    /// `mcvr-server render ARGS`: its standard output; fails the test on a
    /// non-zero exit.
    std::string offline(const std::string& args) {
        const std::string command = std::string(MCVR_SERVER_EXE) + " render " + args + " 2>&1";
        FILE* p = popen(command.c_str(), "r");
        std::string out;
        char buffer[4096];
        while (p && std::fgets(buffer, sizeof buffer, p)) out += buffer;
        const int status = p ? pclose(p) : -1;
        EXPECT_EQ(status, 0) << command << "\n" << out;
        return out;
    }

    std::filesystem::path saved(const HttpReply& r, const std::string& name) {
        const auto path = scratch.path() / name;
        writeFile(path, r.body);
        return path;
    }

    TempDir scratch;

  private:
    std::filesystem::path downloadedCloud(const std::string& params, const std::string& name,
                                          const std::string& volume = "blob") {
        // The render routes' own cloud: 16-bit positions in 64K chunks.
        const std::string query =
            "?samples=" + std::to_string(kCloudSamples) + "&coding=plain&chunks=64K" + params;
        const nlohmann::json status = waitForCloud("/api/v1/volumes/" + volume + "/cloud" + query);
        const HttpReply bytes = get(status["url"].get<std::string>());
        EXPECT_EQ(bytes.status, 200);
        const auto path = scratch.path() / (name + ".mcpc");
        writeFile(path, bytes.body);
        return path;
    }
};

}  // namespace mcvr::test
