#pragma once
// A real mcvr HTTP server on an ephemeral loopback port, over a temporary
// data folder of small NRRD volumes and a temporary cache folder, with its
// log lines kept for the tests to read; with `tls` set, an HTTPS server
// (TestCertificates) that get() asks over HTTPS.

#include <algorithm>
#include <chrono>
#include <memory>
#include <mutex>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/cloud/chunk_schedule.h"
#include "server/app/http_server.h"
#include "server/cache/cloud_identity.h"
#include "tests/core/volume/volume_test_files.h"
#include "tests/server/https_test_client.h"
#include "tests/support/test_certificates.h"

namespace mcvr::test {

/// Writes NAME.nhdr and NAME.raw (uint8, detached) into `dir`: a smooth
/// blob with a non-zero floor, so that every voxel can be sampled.
inline void writeNrrdVolume(const std::filesystem::path& dir, const std::string& name, int n,
                            const std::string& dataFile = "") {
    std::vector<double> v;
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) v.push_back(double(1 + (i * 7 + j * 3 + k * 5) % 50));
    const std::string raw = dataFile.empty() ? name + ".raw" : dataFile;
    if (dataFile.empty()) writeFile(dir / raw, encodeSamples(v, ScalarType::UInt8));
    const std::string sizes = std::to_string(n) + " " + std::to_string(n) + " " + std::to_string(n);
    writeFile(dir / (name + ".nhdr"), "NRRD0004\ntype: uchar\ndimension: 3\nsizes: " + sizes +
                                          "\nspacings: 1 1 2\nencoding: raw\ndata file: " + raw +
                                          "\n");
}

/// Where a stream of a default-layout cloud of `cloudSamples` stops for a
/// budget of `budget` samples: the budget rounded up to the end of a whole
/// chunk of the server's default chunk sizes, at most the whole cloud.
inline uint64_t wholeChunkEnd(uint64_t cloudSamples, uint64_t budget) {
    CloudHeader h;
    const ChunkSizes sizes = ChunkSizes::parse(protocol::kDefaultChunkSizes, "chunks");
    h.sampleCount = cloudSamples;
    h.chunkSamples = sizes.chunkSamples;
    h.chunkSchedule = sizes.schedule;
    if (budget >= cloudSamples) return cloudSamples;
    return firstSampleOfChunk(h, chunkOfSample(h, budget - 1) + 1);
}

/// The first progressive frame a view wrote into `dir` (frame_00_*.png),
/// or "" when there is none.
inline std::string firstFrameFile(const std::filesystem::path& dir) {
    for (const auto& e : std::filesystem::directory_iterator(dir))
        if (e.path().filename().string().rfind("frame_00_", 0) == 0)
            return e.path().filename().string();
    return "";
}

/// The value of one sample ("name{labels}") of a /metrics text, or -1 if absent.
inline double metricValue(const std::string& text, const std::string& sample) {
    const std::string key = sample + " ";
    size_t at = 0;
    while ((at = text.find(key, at)) != std::string::npos) {
        if (at == 0 || text[at - 1] == '\n') return std::stod(text.substr(at + key.size()));
        at += key.size();
    }
    return -1;
}

/// The transports a parametrised suite runs over: HTTP and WS, or HTTPS and WSS.
enum class Transport { Plain, Tls };

inline std::string transportName(const ::testing::TestParamInfo<Transport>& info) {
    return info.param == Transport::Tls ? "tls" : "plain";
}

/// Server limits short enough for tests of timeouts to run quickly.
inline server::HttpServerLimits testLimits() {
    server::HttpServerLimits l;
    l.idleTimeout = std::chrono::milliseconds(1500);
    l.readTimeout = std::chrono::milliseconds(400);
    l.writeTimeout = std::chrono::milliseconds(2000);
    l.shutdownTimeout = std::chrono::milliseconds(5000);
    l.maxSamples = uint64_t(8) << 20;
    // Every test client is 127.0.0.1 and polls faster than one client's
    // request rate; the tests of the shares set their own.
    l.clientRequestRate = 0;
    return l;
}

class ServerFixture : public ::testing::Test {
  protected:
    void SetUp() override {
        dataDir = data.path();
        cacheDir = cache.path();
        writeNrrdVolume(dataDir, "blob", 12);
        writeNrrdVolume(dataDir, "cube", 8);
    }
    void TearDown() override {
        if (server) server->stop();
    }

    void startServer(server::HttpServerLimits limits = testLimits()) {
        server::ServerConfig config;
        config.dataDir = dataDir;
        config.cacheDir = cacheDir;
        config.port = 0;
        config.limits = limits;
        config.render = renderLimits;
        config.webDir = webDir;
        config.publicUrl = publicUrl;
        config.allowHosts = allowHosts;
        config.corsOrigins = corsOrigins;
        config.trustProxy = trustProxy;
        config.ioThreads = ioThreads;
        if (tls) {
            config.tlsCert = TestCertificates::shared().cert;
            config.tlsKey = TestCertificates::shared().key;
        }
        log = std::make_unique<server::ServerLog>([this](const std::string& line) {
            std::lock_guard lock(logMutex);
            logLines.push_back(line);
        });
        server = std::make_unique<server::HttpServer>(config, *log);
        server->start();
        port = server->port();
    }

    /// One request over HTTP, or HTTPS when the server is TLS.
    HttpReply request(const std::string& target, const HeaderList& headers = {},
                      bhttp::verb method = bhttp::verb::get) {
        if (!tls) return httpRequest(port, target, headers, method);
        return httpsRequest(port, target, TestCertificates::shared().ca.string(), headers, method);
    }
    HttpReply get(const std::string& target, const HeaderList& headers = {}) {
        return request(target, headers);
    }
    nlohmann::json getJson(const std::string& target, int expectedStatus) {
        const HttpReply r = get(target);
        EXPECT_EQ(r.status, expectedStatus) << target << ": " << r.body;
        EXPECT_EQ(r.header("content-type"), "application/json");
        return nlohmann::json::parse(r.body);
    }

    /// Polls the cloud URL until the cloud is ready; returns its last status.
    nlohmann::json waitForCloud(const std::string& target,
                                std::chrono::seconds limit = std::chrono::seconds(60)) {
        const auto deadline = std::chrono::steady_clock::now() + limit;
        nlohmann::json j;
        while (std::chrono::steady_clock::now() < deadline) {
            const HttpReply r = get(target);
            j = nlohmann::json::parse(r.body);
            if (r.status == 200 && j.value("state", "") == "ready") return j;
            EXPECT_TRUE(r.status == 202 || r.status == 200) << r.status << " " << r.body;
            if (r.status != 202 && r.status != 200) return j;
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
        ADD_FAILURE() << target << " not ready within the time limit: " << j.dump();
        return j;
    }

    /// The value of one sample of /metrics ("name{labels}"), or -1 if absent.
    double metric(const std::string& sample) { return metricValue(get("/metrics").body, sample); }

    /// Guards volumes for the next startServer(), as `serve --tokens FILE`
    /// with `json` in FILE.
    void useTokens(const std::string& json) {
        renderLimits.tokensFile = settings.path() / "tokens.json";
        writeFile(renderLimits.tokensFile, json);
    }

    /// The log lines holding `text`.
    size_t logCount(const std::string& text) {
        std::lock_guard lock(logMutex);
        return size_t(std::count_if(logLines.begin(), logLines.end(), [&](const std::string& l) {
            return l.find(text) != std::string::npos;
        }));
    }

    bool logHas(const std::string& text) {
        std::lock_guard lock(logMutex);
        for (const auto& l : logLines)
            if (l.find(text) != std::string::npos) return true;
        return false;
    }

    server::RenderLimits renderLimits;     ///< for the image endpoints
    std::filesystem::path webDir;          ///< the viewer's files; empty serves none
    std::string publicUrl;                 ///< --public-url
    std::vector<std::string> allowHosts;   ///< --allow-host
    std::vector<std::string> corsOrigins;  ///< --cors-origin
    bool trustProxy = false;               ///< --trust-proxy
    int ioThreads = 2;
    bool tls = false;  ///< serve HTTPS and WSS (--tls-cert, --tls-key)
    TempDir data, cache, settings;
    std::filesystem::path dataDir, cacheDir;
    std::unique_ptr<server::ServerLog> log;
    std::unique_ptr<server::HttpServer> server;
    uint16_t port = 0;
    std::mutex logMutex;
    std::vector<std::string> logLines;
};

}  // namespace mcvr::test
