// The scale-out of docker/compose.yaml without Docker: three real
// `mcvr-server serve` processes over one shared cache folder behind
// docker/nginx.conf on loopback. Clients stream through nginx, each over a
// slow link of its own so that its stream lasts seconds; one replica is
// killed with SIGKILL while it streams, and every client finishes through
// another with the image of an uninterrupted stream, bit for bit. The cloud
// is built once across the processes (the cache's lock files), nginx serves
// repeated cloud bytes from its cache, and renders keep answering with one
// replica dead, at the cost of one failed connect at most (max_fails).

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "bench/throttle_proxy.h"
#include "core/image/image_io.h"
#include "tests/server/nginx_fixture.h"
#include "tests/server/replicas/replica_set.h"
#include "tests/server/server_fixture.h"

namespace mcvr::test {
namespace {

using namespace std::chrono_literals;
using json = nlohmann::json;

constexpr uint64_t kCloudSamples = uint64_t(4) << 20;
constexpr uint64_t kBudget = 3000000;  // not a chunk boundary: the stop rule rounds up
const std::string kView = "--size 64x64 --azimuth 30 --elevation 20";  // the clients' view

std::string fileBytes(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

/// The sample a client's "resuming from sample N" note names, 0 without one.
uint64_t resumedAt(const std::string& output) {
    const std::string note = "resuming from sample ";
    const size_t at = output.find(note);
    return at == std::string::npos ? 0 : std::stoull(output.substr(at + note.size()));
}

/// A client's view through nginx, over a link of its own.
struct ViewClient {
    std::unique_ptr<bench::ThrottleProxy> link;
    Child child;
    std::filesystem::path out, log;
    int exitCode = -2;

    json session() const { return json::parse(fileBytes(out / "session.json")); }
    std::string output() const { return fileBytes(log); }
};

class Replicas : public ServerFixture {
  protected:
    void SetUp() override {
        if (const std::string why = nginxMissing(); !why.empty()) GTEST_SKIP() << why;
        ServerFixture::SetUp();
        set.start(3, dataDir, cacheDir, logs.path(), {"--render-cloud-samples", "1M"});
        nginx.start(proxyDir.path(), set.ports());
    }
    void TearDown() override {
        for (ViewClient& c : clients)
            if (c.exitCode == -2 && c.child.pid > 0) waitExit(c.child.pid, 0s);
        EXPECT_EQ(nginx.stop(), 0) << nginx.errorLog();
        EXPECT_TRUE(set.stop()) << "a replica did not stop cleanly on SIGTERM";
        ServerFixture::TearDown();
    }

    /// Starts a client streaming the blob through nginx over a link of 16
    /// Mbit/s: the stream of kBudget samples takes about two seconds.
    void startClient() {
        ViewClient c;
        c.link =
            std::make_unique<bench::ThrottleProxy>(nginx.port(), bench::LinkShape{16e6, 2000us});
        c.out = logs.path() / ("view" + std::to_string(clients.size()));
        c.log = logs.path() / ("view" + std::to_string(clients.size()) + ".log");
        c.child = startChildLogged(
            MCVR_CLIENT_EXE,
            {"view", "http://127.0.0.1:" + std::to_string(c.link->port()) + "/api/v1/volumes/blob",
             "--cloud-samples", std::to_string(kCloudSamples), "--samples", std::to_string(kBudget),
             "--size", "64x64", "--azimuth", "30", "--elevation", "20", "--residual", "0", "--out",
             c.out.string()},
            c.log.string());
        clients.push_back(std::move(c));
    }

    /// The first replica found streaming, within 30 s; null when none is.
    Replica* streamingReplica() {
        const auto deadline = std::chrono::steady_clock::now() + 30s;
        while (std::chrono::steady_clock::now() < deadline) {
            for (Replica& r : set.replicas())
                if (r.running() && r.streaming()) return &r;
            std::this_thread::sleep_for(10ms);
        }
        return nullptr;
    }

    /// Sums one /metrics sample over the running replicas.
    double metricSum(const std::string& sample) {
        double sum = 0;
        for (const Replica& r : set.replicas())
            if (r.running())
                sum += std::max(0.0, metricValue(httpGet(r.port, "/metrics").body, sample));
        return sum;
    }

    /// `mcvr-server render` of the first wholeChunkEnd(kCloudSamples,
    /// kBudget) samples of cloud `hash` in the shared cache, with the
    /// clients' view: its float image.
    std::vector<float> offlineImage(const std::string& hash) {
        const auto ref = logs.path() / "offline.exr";
        const ProgramRun r = runProgram(
            MCVR_SERVER_EXE,
            "render " + (cacheDir / "clouds" / (hash + ".mcpc")).string() + " --prefix " +
                std::to_string(wholeChunkEnd(kCloudSamples, kBudget)) + " " + kView + " -o " +
                (logs.path() / "offline.png").string() + " --float " + ref.string());
        EXPECT_EQ(r.exitCode, 0) << r.output;
        return r.exitCode == 0 ? readImageFloat(ref.string()).data : std::vector<float>{};
    }

    size_t cloudFiles() const {
        size_t n = 0;
        for (const auto& e : std::filesystem::directory_iterator(cacheDir / "clouds"))
            n += e.path().extension() == ".mcpc";
        return n;
    }

    /// nginx's failed connects to `r` (it logs each).
    size_t failedConnects(const Replica& r) const {
        const std::string errors = nginx.errorLog();
        const std::string upstream = "127.0.0.1:" + std::to_string(r.port);
        size_t n = 0;
        for (size_t at = errors.find("connect() failed"); at != std::string::npos;
             at = errors.find("connect() failed", at + 1)) {
            const size_t end = errors.find('\n', at);
            n += errors.substr(at, end - at).find(upstream) != std::string::npos;
        }
        return n;
    }

    TempDir logs, proxyDir;
    ReplicaSet set;
    NginxProxy nginx;
    std::vector<ViewClient> clients;
};

TEST_F(Replicas, StreamsResumeThroughAnotherReplicaWhenOneIsKilled) {
    for (int i = 0; i < 3; ++i) startClient();
    Replica* victim = streamingReplica();
    ASSERT_NE(victim, nullptr) << "no replica began a stream";
    // The cloud exists once its stream has begun: built by one replica,
    // which held the lock while the others that were asked waited for it.
    EXPECT_EQ(metricSum("mcvr_clouds_built_total"), 1);
    EXPECT_GE(metricSum("mcvr_cloud_jobs_total{outcome=\"started\"}"), 2);
    EXPECT_EQ(cloudFiles(), 1u);
    std::this_thread::sleep_for(300ms);  // its client holds samples: the resume must skip them
    set.killHard(*victim);
    const auto killed = std::chrono::steady_clock::now();

    int reconnects = 0;
    for (ViewClient& c : clients) {
        c.exitCode = waitExit(c.child.pid, 90s);
        ASSERT_EQ(c.exitCode, 0) << c.output();
        const json s = c.session();
        EXPECT_EQ(s["samples"], wholeChunkEnd(kCloudSamples, kBudget)) << s.dump();
        EXPECT_EQ(s["reason"], "stop_rule");
        EXPECT_LE(s["reconnects"], 1) << c.output();  // one resume, nginx does the retry
        reconnects += s["reconnects"].get<int>();
        if (s["reconnects"] == 1) {
            // Resumed past what it held, so that a sample counted twice would show.
            EXPECT_GT(resumedAt(c.output()), 0u) << c.output();
        }
    }
    EXPECT_GE(reconnects, 1) << "no client's stream was cut";
    // Every sample counted once: each image, the resumed ones' too, is the
    // offline render of the cloud's prefix, value for value.
    const std::vector<float> offline = offlineImage(clients[0].session()["cloud"]);
    ASSERT_FALSE(offline.empty());
    for (const ViewClient& c : clients)
        EXPECT_TRUE(readImageFloat((c.out / "final.exr").string()).data == offline)
            << c.out << ": not the offline render's image";
    const double window =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - killed).count();
    EXPECT_LE(failedConnects(*victim), 1 + size_t(window / 10.0)) << nginx.errorLog();
}

TEST_F(Replicas, CloudBytesAreCachedAndRendersAnswerWithAReplicaKilled) {
    const std::string cloud = "/api/v1/volumes/blob/cloud?samples=200000&seed=5&coding=plain";
    json ready = json::object();
    for (int i = 0; i < 500 && ready.value("state", "") != "ready"; ++i) {
        ready = json::parse(httpGet(nginx.port(), cloud).body);
        std::this_thread::sleep_for(20ms);
    }
    ASSERT_EQ(ready["state"], "ready") << ready.dump();
    const std::string path = ready["url"];
    const HttpReply first = httpGet(nginx.port(), path);
    EXPECT_EQ(first.status, 200);
    EXPECT_EQ(first.header("x-cache-status"), "MISS");

    Replica& victim = set.replicas()[0];
    set.killHard(victim);
    const HttpReply second = httpGet(nginx.port(), path);
    EXPECT_EQ(second.status, 200);
    EXPECT_EQ(second.header("x-cache-status"), "HIT");
    EXPECT_TRUE(second.body == first.body);
    for (int i = 0; i < 6; ++i) {
        const HttpReply r = httpGet(nginx.port(),
                                    "/api/v1/volumes/blob/render?width=32&height=32"
                                    "&samples=64K&azimuth=" +
                                        std::to_string(10 * i));
        EXPECT_EQ(r.status, 200) << r.body;
        EXPECT_EQ(r.header("x-samples"), "65536");
    }
    // Eight requests over three replicas: nginx tried the dead one once,
    // passed the request on, and left it alone after.
    EXPECT_EQ(failedConnects(victim), 1u) << nginx.errorLog();
}

}  // namespace
}  // namespace mcvr::test
