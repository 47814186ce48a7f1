#pragma once
// Three `mcvr-server serve` processes over one shared cache folder and one
// data folder, as docker/compose.yaml lays them out (no per-client shares:
// nginx keeps them; nginx asks for its upstream by the name "mcvr"), each
// on a loopback port of its own and logging into a file the tests read.

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "tests/server/http_test_client.h"
#include "tests/server/nginx_fixture.h"
#include "tests/support/child_process.h"

namespace mcvr::test {

/// One replica: its process, its port and its log file.
struct Replica {
    Child child;
    uint16_t port = 0;
    std::filesystem::path log;

    bool running() const { return child.pid > 0; }

    std::string logText() const {
        std::ifstream in(log);
        return std::string(std::istreambuf_iterator<char>(in), {});
    }

    /// The log lines holding `text`.
    size_t logCount(const std::string& text) const {
        const std::string all = logText();
        size_t n = 0;
        for (size_t at = all.find(text); at != std::string::npos; at = all.find(text, at + 1)) ++n;
        return n;
    }

    /// A stream this replica has begun and not ended.
    bool streaming() const {
        return logCount("\"event\":\"stream_start\"") > logCount("\"event\":\"stream_done\"");
    }
};

class ReplicaSet {
  public:
    /// Starts `count` replicas of MCVR_SERVER_EXE serving `data` over the
    /// cache folder `cache`, with `extra` options, and waits until each
    /// answers /healthz. Throws when one does not within 20 s.
    void start(int count, const std::filesystem::path& data, const std::filesystem::path& cache,
               const std::filesystem::path& logDir, const std::vector<std::string>& extra = {}) {
        for (int i = 0; i < count; ++i) {
            Replica r;
            r.port = freePort();
            r.log = logDir / ("replica" + std::to_string(i) + ".log");
            std::vector<std::string> args = {"serve",
                                             "--data",
                                             data.string(),
                                             "--cache",
                                             cache.string(),
                                             "--port",
                                             std::to_string(r.port),
                                             "--client-connections",
                                             "0",
                                             "--client-rate",
                                             "0",
                                             "--allow-host",
                                             "mcvr"};
            args.insert(args.end(), extra.begin(), extra.end());
            r.child = startChildLogged(MCVR_SERVER_EXE, args, r.log.string());
            replicas_.push_back(r);
        }
        for (const Replica& r : replicas_) waitUntilAnswering(r);
    }

    /// SIGKILL: the replica dies mid-stream, with no goodbye to its clients.
    void killHard(Replica& r) {
        kill(r.child.pid, SIGKILL);
        waitExit(r.child.pid, std::chrono::seconds(10));
        r.child.pid = -1;
    }

    /// SIGTERM to every replica still running; true when each exited 0.
    bool stop() {
        bool clean = true;
        for (Replica& r : replicas_) {
            if (!r.running()) continue;
            kill(r.child.pid, SIGTERM);
            clean = waitExit(r.child.pid, std::chrono::seconds(15)) == 0 && clean;
            r.child.pid = -1;
        }
        return clean;
    }
    ~ReplicaSet() { stop(); }

    std::vector<Replica>& replicas() { return replicas_; }
    std::vector<uint16_t> ports() const {
        std::vector<uint16_t> p;
        for (const Replica& r : replicas_) p.push_back(r.port);
        return p;
    }

  private:
    static void waitUntilAnswering(const Replica& r) {
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
        while (std::chrono::steady_clock::now() < deadline) {
            try {
                if (httpGet(r.port, "/healthz").status == 200) return;
            } catch (const std::exception&) {
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
        throw std::runtime_error("replica on port " + std::to_string(r.port) +
                                 " did not answer: " + r.logText());
    }

    std::vector<Replica> replicas_;
};

}  // namespace mcvr::test
