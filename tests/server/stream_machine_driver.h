#pragma once
// Drives a stream's protocol machine in memory, as its Beast adapter would,
// with a clock the test moves: a real cloud file of a small volume, a cache
// the test scripts (FakeClouds), and a peer (MachineDriver) that keeps what
// the machine writes and completes its writes at once, late or never.

#include <algorithm>
#include <chrono>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/cloud/chunk_file.h"
#include "core/cloud/cloud_reader.h"
#include "core/cloud/cloud_writer.h"
#include "core/sampling/preprocess.h"
#include "protocol/protocol.h"
#include "server/stream/stream_machine.h"
#include "tests/core/volume/volume_test_files.h"
#include "tests/support/test_volumes.h"

namespace mcvr::test {

/// A cloud file written once per process: plain unorm16 chunks of 256, 512
/// and then 1024 samples (about 6 KB each), as a cache would hold it.
struct TestCloud {
    std::filesystem::path path;
    CloudHeader header;
    std::string hash;
};

inline constexpr uint64_t kTestCloudSamples = 200000;

inline const TestCloud& testCloud() {
    static TempDir dir;
    static const TestCloud cloud = [] {
        const auto volume = makeLumpyVolume(12, 10, 8);
        PreprocessOptions options;
        options.samples = kTestCloudSamples;
        options.chunkSamples = 1024;
        options.chunkSchedule = {256, 512};
        const PointCloud points = preprocess(*volume, options);
        const std::string hash = points.header().contentHash();
        const auto path = dir / (hash + ".mcpc");
        saveCloud(path, points);
        return TestCloud{path, CloudReader(path).header(), hash};
    }();
    return cloud;
}

/// A `stream` request for the test cloud by its id.
inline protocol::Stream testCloudRequest(uint64_t firstSample = 0,
                                         protocol::StopRule stop = protocol::SampleCountStop{
                                             protocol::kMaxSamples}) {
    protocol::Stream s;
    s.cloud.id = protocol::CloudId::fromHex(testCloud().hash);
    s.firstSample = firstSample;
    s.stop = stop;
    return s;
}

/// The framed bytes of chunks [first, first + count) of the test cloud.
inline std::vector<uint8_t> testCloudChunks(uint64_t first, uint64_t count) {
    ChunkFile file(testCloud().path);
    return file.read(first, count);
}

/// A cache the test scripts. request() answers `statuses` in turn (the
/// last one again once they run out); find() gives `files`, or says a
/// check is under way for the hashes in `checking`.
class FakeClouds final : public server::StreamClouds {
  public:
    std::vector<server::CloudStatus> statuses;
    std::map<std::string, std::filesystem::path> files;
    std::set<std::string> checking;
    /// When set, request() and find() refuse with this code.
    std::optional<protocol::ErrorCode> refuse;
    std::vector<protocol::CloudParams> requested;  ///< what request() was asked
    int opens = 0;

    /// Offers the test cloud, ready.
    void offerTestCloud() {
        files[testCloud().hash] = testCloud().path;
        server::CloudStatus ready;
        ready.state = server::CloudStatus::State::Ready;
        ready.hash = testCloud().hash;
        ready.progress = 1.0;
        statuses = {ready};
    }

    /// The test cloud's file is being checked: not offered yet.
    void checkTestCloud() {
        files.clear();
        checking.insert(testCloud().hash);
    }

    server::CloudStatus request(const protocol::CloudParams& params) override {
        if (refuse) throw protocol::ProtocolError("the queue is full", *refuse);
        requested.push_back(params);
        if (statuses.empty()) return {};
        const server::CloudStatus s = statuses.front();
        if (statuses.size() > 1) statuses.erase(statuses.begin());
        return s;
    }

    std::optional<std::filesystem::path> find(const std::string& hash, bool* check) override {
        if (refuse) throw protocol::ProtocolError("the queue is full", *refuse);
        if (check) *check = checking.count(hash) > 0;
        const auto it = files.find(hash);
        if (it == files.end()) return std::nullopt;
        return it->second;
    }

    std::unique_ptr<server::ChunkSource> open(const std::filesystem::path& path) override {
        ++opens;
        return server::openChunkFile(path);
    }
};

/// A building status in the cache's words.
inline server::CloudStatus building(const std::string& phase, double progress) {
    server::CloudStatus s;
    s.state = server::CloudStatus::State::Building;
    s.phase = phase;
    s.progress = progress;
    return s;
}

class MachineDriver {
  public:
    using Clock = server::StreamMachine::Clock;
    using Kind = server::TransportFailure::Kind;
    using Operation = server::TransportFailure::Operation;

    /// `previews`: the server's preview cache, none by default.
    explicit MachineDriver(server::StreamLimits streamLimits = {},
                           std::chrono::milliseconds writeTimeout = std::chrono::seconds(30),
                           uint64_t maxSamples = uint64_t(1) << 24,
                           server::PreviewCache* previews = nullptr)
        : limits(streamLimits), log([this](const std::string& line) { logLines.push_back(line); }) {
        auto fake = std::make_unique<FakeClouds>();
        clouds = fake.get();
        clouds->offerTestCloud();
        machine = std::make_unique<server::StreamMachine>(
            server::StreamMachine::Shared{limits, writeTimeout, maxSamples, metrics, connections,
                                          log, previews},
            std::move(fake), "lumpy", "127.0.0.1:5000", now);
    }

    // ---- events, each performed as the adapter would ----------------------

    void accept() { perform(machine->onAccepted(now)); }
    void text(const std::string& message) { perform(machine->onMessage(true, message, now)); }
    void binary(const std::string& message) { perform(machine->onMessage(false, message, now)); }
    void send(const protocol::ClientMessage& m) { text(protocol::serialize(m)); }
    void tick() { perform(machine->onTick(now)); }
    /// Moves the clock on by `d`, then ticks.
    void advance(Clock::duration d) {
        now += d;
        tick();
    }
    void stop() { perform(machine->onStop(now)); }
    void fail(Kind kind, Operation operation, const std::string& message = "") {
        if (operation == Operation::Write) inFlight.reset();
        perform(machine->onFailed({operation, kind, message}, now));
    }
    /// The write in flight ends; it counts as received.
    void completeWrite() {
        ASSERT_TRUE(inFlight) << "no write in flight";
        const auto m = std::move(inFlight);
        inFlight.reset();
        received.push_back(m);
        perform(machine->onWritten(m->frame ? m->frameBytes() : m->text.size(), now));
    }
    void closeDone() { perform(machine->onCloseDone(now)); }

    // ---- the exchange's usual steps ---------------------------------------

    /// Accepts, sends hello and checks the welcome.
    void greet(int64_t version = protocol::kProtocolVersion) {
        accept();
        send(protocol::Hello{version, "driver/1"});
        ASSERT_TRUE(last<protocol::Welcome>()) << "no welcome";
    }
    /// Asks for the test cloud by its id.
    void streamTestCloud(uint64_t firstSample = 0,
                         protocol::StopRule stop = protocol::SampleCountStop{
                             protocol::kMaxSamples}) {
        send(testCloudRequest(firstSample, stop));
    }
    /// Acknowledges every frame received and not yet acknowledged, in order.
    void ackFrames() {
        const auto all = frames();
        for (size_t i = acked_; i < all.size(); ++i)
            send(protocol::Ack{all[i].header.sequence, 0, 0});
        acked_ = std::max(acked_, all.size());
    }
    /// Acknowledges every frame as it comes, until no more come.
    void streamToTheEnd() {
        for (int i = 0; i < 100000 && !dropped; ++i) {
            const size_t before = acked_;
            ackFrames();
            if (acked_ == before) break;
        }
    }

    // ---- what the peer has received ---------------------------------------

    std::vector<protocol::ServerMessage> texts() const {
        std::vector<protocol::ServerMessage> out;
        for (const auto& m : received)
            if (!m->frame) out.push_back(protocol::parseServerMessage(m->text));
        return out;
    }
    /// A frame received, checked by decodeFrame.
    struct Frame {
        protocol::FrameHeader header;
        std::vector<uint8_t> payload;
    };
    std::vector<Frame> frames() const {
        std::vector<Frame> out;
        for (const auto& m : received) {
            if (!m->frame) continue;
            std::vector<uint8_t> bytes(m->head.begin(), m->head.end());
            bytes.insert(bytes.end(), m->payload.begin(), m->payload.end());
            const protocol::FrameView v = protocol::decodeFrame(bytes);
            out.push_back({v.header, {v.payload.begin(), v.payload.end()}});
        }
        return out;
    }
    /// The last text message received, when it is a T.
    template <class T>
    std::optional<T> last() const {
        for (auto it = received.rbegin(); it != received.rend(); ++it) {
            if ((*it)->frame) continue;
            const protocol::ServerMessage m = protocol::parseServerMessage((*it)->text);
            if (const T* t = std::get_if<T>(&m)) return *t;
            return std::nullopt;
        }
        return std::nullopt;
    }
    template <class T>
    size_t count() const {
        size_t n = 0;
        for (const auto& m : texts()) n += std::holds_alternative<T>(m);
        return n;
    }
    /// Expects the last message to be `done` for `reason` at `samples`.
    void expectDone(protocol::DoneReason reason, uint64_t samples) const {
        const auto done = last<protocol::Done>();
        ASSERT_TRUE(done) << "no done last";
        EXPECT_EQ(done->reason, reason);
        EXPECT_EQ(done->samples, samples);
    }
    /// The last error received, or none.
    std::optional<protocol::ErrorMessage> error() const { return last<protocol::ErrorMessage>(); }

    bool logHas(const std::string& text) const {
        return std::any_of(logLines.begin(), logLines.end(),
                           [&](const std::string& l) { return l.find(text) != std::string::npos; });
    }
    /// A sample of the streams' metrics ("name{labels}"), 0 when absent.
    double streamMetric(const std::string& sample) const {
        std::string text;
        metrics.text(text);
        return sampleValue(text, sample);
    }
    /// Connections closed for `reason`.
    double closedFor(const std::string& reason) const {
        std::string text;
        connections.text(text);
        return sampleValue(text, "mcvr_http_connections_closed_total{reason=\"" + reason + "\"}");
    }

    // ---- state ------------------------------------------------------------

    server::StreamLimits limits;
    server::StreamMetrics metrics;
    server::HttpMetrics connections;
    std::vector<std::string> logLines;
    server::ServerLog log;
    FakeClouds* clouds = nullptr;
    Clock::time_point now = Clock::time_point{} + std::chrono::hours(1);
    std::unique_ptr<server::StreamMachine> machine;

    /// Whether the peer reads: its writes complete as soon as they are asked for.
    bool reading = true;
    /// Whether the peer answers the close handshake.
    bool answersClose = true;
    /// Whether dropping the connection fails the write in flight, as closing
    /// a socket does; otherwise the test completes it.
    bool dropFailsWrites = true;
    std::vector<std::shared_ptr<const server::OutgoingMessage>> received;
    std::shared_ptr<const server::OutgoingMessage> inFlight;
    int writesAsked = 0;
    bool closeStarted = false;
    std::optional<server::Disconnect> dropped;

  private:
    static double sampleValue(const std::string& text, const std::string& sample) {
        const std::string key = "\n" + sample + " ";
        const size_t at = text.find(key);
        return at == std::string::npos ? 0.0 : std::stod(text.substr(at + key.size()));
    }

    // Actions take effect as the adapter's would: the writes and the close
    // they start end later, after the whole batch was performed.
    void perform(const server::StreamActions& actions) {
        bool closeAsked = false;
        for (const auto& a : actions) {
            if (const auto* w = std::get_if<server::WriteMessage>(&a)) {
                EXPECT_FALSE(inFlight) << "a second write while one is in flight";
                EXPECT_FALSE(dropped) << "a write after the connection was dropped";
                inFlight = w->message;
                ++writesAsked;
            } else if (std::holds_alternative<server::CloseHandshake>(a)) {
                EXPECT_FALSE(closeStarted) << "a second close handshake";
                closeStarted = closeAsked = true;
            } else {
                EXPECT_FALSE(dropped) << "dropped twice";
                dropped = std::get<server::Disconnect>(a);
            }
        }
        if (dropped && inFlight && dropFailsWrites)
            return fail(Kind::Other, Operation::Write, "Operation canceled");
        if (reading && inFlight) completeWrite();
        if (closeAsked && answersClose && !dropped) closeDone();
    }

    size_t acked_ = 0;
};

}  // namespace mcvr::test
