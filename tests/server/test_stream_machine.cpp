// The stream's protocol machine, rule by rule, in memory: no socket, a
// clock the test moves, a scripted cache and a real cloud file.

#include <gtest/gtest.h>

#include "core/cloud/chunk_schedule.h"
#include "tests/server/stream_machine_driver.h"

namespace mcvr::test {
namespace {

using namespace protocol;
using namespace std::chrono_literals;
using server::StreamLimits;

constexpr size_t npos = std::string::npos;

uint64_t chunkStart(uint64_t chunk) {
    return firstSampleOfChunk(testCloud().header, chunk);
}

/// Expects the last message to be an error with `code` whose text holds `text`.
void expectError(const MachineDriver& d, ErrorCode code, const std::string& text = "") {
    const auto e = d.error();
    ASSERT_TRUE(e) << "no error message last";
    EXPECT_EQ(e->code, code) << e->message;
    EXPECT_NE(e->message.find(text), npos) << e->message;
}

/// Expects the connection to have been closed with a handshake for `reason`.
void expectClosed(const MachineDriver& d, const std::string& reason) {
    EXPECT_TRUE(d.closeStarted);
    ASSERT_TRUE(d.dropped);
    EXPECT_EQ(d.dropped->reason, reason);
    EXPECT_EQ(d.closedFor(reason), 1);
    EXPECT_TRUE(d.machine->closed());
}

// The idle and ack deadline the timeout tests run against.
StreamLimits idleTimeoutOf2s() {
    StreamLimits l;
    l.streamIdleTimeout = 2s;
    return l;
}

// No error up to the 2 s deadline, the timeout `text` one millisecond after.
void expectTimeoutJustAfter2s(MachineDriver& d, const std::string& text) {
    d.advance(2s);
    EXPECT_EQ(d.count<ErrorMessage>(), 0u);
    d.advance(1ms);
    expectError(d, ErrorCode::Timeout, text);
}

void expectOpen(const MachineDriver& d) {
    EXPECT_FALSE(d.closeStarted);
    EXPECT_FALSE(d.dropped);
}

Stream byParameters(uint64_t samples, SamplingMethod method = SamplingMethod::MonteCarlo) {
    Stream s;
    s.cloud.params = protocol::CloudParams{"lumpy", samples, method};
    return s;
}

// ---- hello ------------------------------------------------------------------

TEST(StreamMachine, TheTransportIsSetUpFromTheLimits) {
    StreamLimits l;
    l.streamIdleTimeout = 7s;
    MachineDriver d(l, 3s);
    const auto t = d.machine->transport();
    EXPECT_EQ(t.handshakeTimeout, 3s);
    EXPECT_EQ(t.idleTimeout, 7s);
    EXPECT_EQ(t.readLimit, 16 * size_t(kMaxClientMessageBytes));
    EXPECT_EQ(t.tickInterval, 100ms);
    EXPECT_EQ(t.serverName.rfind("mcvr-server/", 0), 0u) << t.serverName;
}

TEST(StreamMachine, HelloIsAnsweredWithWelcomeAndTheServersLimits) {
    StreamLimits l;
    l.streamMaxUnackedFrames = 5;
    l.streamMaxFrameBytes = 1 << 20;
    MachineDriver d(l);
    d.accept();
    EXPECT_TRUE(d.received.empty()) << "nothing comes before the client's hello";
    d.send(Hello{1, "driver/1"});
    const auto w = d.last<Welcome>();
    ASSERT_TRUE(w);
    EXPECT_EQ(w->protocol, 1);
    EXPECT_EQ(w->server, d.machine->transport().serverName);
    EXPECT_EQ(w->limits.maxUnackedFrames, 5u);
    EXPECT_EQ(w->limits.maxFrameBytes, 1u << 20);
    EXPECT_EQ(w->limits.maxMessageBytes, kMaxClientMessageBytes);
    EXPECT_EQ(w->limits.idleTimeoutS, 30.0);
    EXPECT_TRUE(d.logHas("\"event\":\"stream_hello\""));
    EXPECT_TRUE(d.logHas("\"client\":\"driver/1\""));
    expectOpen(d);
}

TEST(StreamMachine, AMessageBeforeHelloIsABadMessageThatCloses) {
    MachineDriver d;
    d.accept();
    d.send(Pause{});
    expectError(d, ErrorCode::BadMessage, "before \"hello\"");
    expectClosed(d, "bad_request");
    EXPECT_EQ(d.streamMetric("mcvr_stream_errors_total{code=\"bad_message\"}"), 1);
}

TEST(StreamMachine, ASecondHelloIsABadRequestAndTheConnectionStays) {
    MachineDriver d;
    d.greet();
    d.send(Hello{});
    expectError(d, ErrorCode::BadRequest, "a second \"hello\"");
    expectOpen(d);
}

TEST(StreamMachine, AnotherVersionIsAnsweredWithVersionMismatchAndClosed) {
    MachineDriver d;
    d.accept();
    d.send(Hello{99, "future/9"});
    const auto m = d.last<VersionMismatch>();
    ASSERT_TRUE(m);
    EXPECT_EQ(m->clientProtocol, 99);
    EXPECT_EQ(m->maxProtocol, kProtocolVersion);
    expectClosed(d, "bad_request");
    EXPECT_TRUE(d.logHas("client speaks protocol 99"));
    EXPECT_EQ(d.streamMetric("mcvr_stream_errors_total{code=\"bad_message\"}"), 0);
}

// ---- message caps -------------------------------------------------------------

TEST(StreamMachine, BinaryMessagesAreBadMessagesThatClose) {
    MachineDriver d;
    d.greet();
    d.binary("MCVF...");
    expectError(d, ErrorCode::BadMessage, "a binary message of 7 bytes");
    expectClosed(d, "bad_request");
}

TEST(StreamMachine, MalformedJsonIsABadMessageThatCloses) {
    MachineDriver d;
    d.greet();
    d.text("{\"type\": \"pause\"");
    expectError(d, ErrorCode::BadMessage);
    expectClosed(d, "bad_request");
}

TEST(StreamMachine, AMessageOverTheCapIsLimitExceededAndOneAtTheCapIsRead) {
    MachineDriver d;
    d.greet();
    std::string atCap = "{\"type\": \"pause\"}";
    atCap.resize(kMaxClientMessageBytes, ' ');
    d.text(atCap);
    expectError(d, ErrorCode::BadRequest, "\"pause\" with no stream running");
    expectOpen(d);
    d.text(atCap + " ");
    expectError(d, ErrorCode::LimitExceeded,
                "a message of 65537 bytes; the limit is " + std::to_string(kMaxClientMessageBytes));
    expectClosed(d, "limit");
}

TEST(StreamMachine, WhatAClosingPeerSaysChangesNothing) {
    MachineDriver d;
    d.answersClose = false;
    d.greet();
    d.binary("x");
    ASSERT_TRUE(d.closeStarted);
    const size_t before = d.received.size();
    d.send(Hello{});
    d.binary("y");
    d.streamTestCloud();
    EXPECT_EQ(d.received.size(), before);
    EXPECT_EQ(d.clouds->opens, 0);
}

// ---- resolving the cloud ------------------------------------------------------

TEST(StreamMachine, ACloudByIdIsDescribedAndSentInWholeChunksToItsEnd) {
    MachineDriver d;
    d.greet();
    d.streamTestCloud();
    const auto texts = d.texts();
    ASSERT_EQ(texts.size(), 2u);
    const auto* c = std::get_if<CloudDescription>(&texts[1]);
    ASSERT_NE(c, nullptr) << messageType(texts[1]);
    EXPECT_EQ(c->header.contentHash(), testCloud().hash);
    EXPECT_EQ(c->firstSample, 0u);
    EXPECT_EQ(c->endSample, kTestCloudSamples);
    d.streamToTheEnd();
    d.expectDone(DoneReason::EndOfCloud, kTestCloudSamples);
    uint64_t chunk = 0, sample = 0, sequence = 0, bytes = 0;
    for (const auto& f : d.frames()) {
        EXPECT_EQ(f.header.sequence, sequence++);
        EXPECT_EQ(f.header.firstChunk, chunk);
        EXPECT_EQ(f.header.firstSample, sample);
        EXPECT_EQ(f.header.cloud.hex(), testCloud().hash);
        EXPECT_EQ(f.payload, testCloudChunks(chunk, f.header.chunkCount)) << "frame " << sequence;
        chunk += f.header.chunkCount;
        sample += f.header.sampleCount;
        bytes += kFrameHeaderBytes + f.payload.size();
    }
    EXPECT_EQ(chunk, chunkCount(testCloud().header));
    EXPECT_EQ(sample, kTestCloudSamples);
    EXPECT_EQ(d.metrics.frames, sequence);
    EXPECT_EQ(d.metrics.chunks, chunk);
    EXPECT_EQ(d.metrics.samples, sample);
    EXPECT_EQ(d.metrics.bytes, bytes);
    EXPECT_EQ(d.metrics.started, 1u);
    EXPECT_EQ(d.streamMetric("mcvr_streams_done_total{reason=\"end_of_cloud\"}"), 1);
    EXPECT_TRUE(d.logHas("\"event\":\"stream_start\""));
    EXPECT_TRUE(d.logHas("\"reason\":\"end_of_cloud\""));
    expectOpen(d);
}

TEST(StreamMachine, AnUnknownCloudIdIsNotFoundAndTheConnectionStays) {
    MachineDriver d;
    d.clouds->files.clear();
    d.greet();
    d.streamTestCloud();
    expectError(d, ErrorCode::NotFound, "no cloud " + testCloud().hash + " on this server");
    expectOpen(d);
    d.clouds->offerTestCloud();
    d.streamTestCloud();
    EXPECT_EQ(d.count<CloudDescription>(), 1u) << "a new stream after the error";
}

TEST(StreamMachine, ACloudBeingCheckedIsWaitedForInTheQueue) {
    MachineDriver d;
    d.clouds->checkTestCloud();
    d.greet();
    d.streamTestCloud();
    const auto p = d.last<Progress>();
    ASSERT_TRUE(p);
    EXPECT_EQ(p->phase, ProgressPhase::Queued);
    d.advance(1s);
    EXPECT_EQ(d.count<Progress>(), 1u) << "the same phase and fraction are told once";
    d.clouds->offerTestCloud();
    d.advance(100ms);
    EXPECT_EQ(d.count<CloudDescription>(), 1u);
    EXPECT_FALSE(d.frames().empty());
}

TEST(StreamMachine, ACloudByParametersIsBuiltWithProgressAtMostEvery200ms) {
    MachineDriver d;
    d.clouds->statuses = {building("queued", 0.0), building("hash", 0.5), building("hash", 0.6),
                          building("hash", 0.7),   building("nap", 0.1),  building("sample", 1.5),
                          building("sample", 1.5)};
    d.greet();
    d.send(byParameters(1000));
    for (int i = 0; i < 6; ++i) d.advance(100ms);
    std::vector<std::pair<ProgressPhase, double>> told;
    for (const auto& m : d.texts())
        if (const auto* p = std::get_if<Progress>(&m)) told.emplace_back(p->phase, p->fraction);
    const std::vector<std::pair<ProgressPhase, double>> expected = {{ProgressPhase::Queued, 0.0},
                                                                    {ProgressPhase::Scan, 0.5},
                                                                    {ProgressPhase::Scan, 0.7},
                                                                    {ProgressPhase::Sample, 1.0}};
    EXPECT_EQ(told, expected);
    EXPECT_EQ(d.count<CloudDescription>(), 0u);
    d.clouds->offerTestCloud();
    d.advance(100ms);
    EXPECT_EQ(d.count<CloudDescription>(), 1u);
    ASSERT_FALSE(d.clouds->requested.empty());
    const protocol::CloudParams& asked = d.clouds->requested.front();
    EXPECT_EQ(asked.samples, 1000u);
    EXPECT_EQ(asked.method, SamplingMethod::MonteCarlo);
    EXPECT_EQ(asked.seed, kDefaultSeed);
}

TEST(StreamMachine, QmcCountsAreRoundedAndCappedByMaxSamples) {
    MachineDriver d({}, 30s, 5000);
    d.greet();
    d.send(byParameters(3000, SamplingMethod::QuasiMonteCarlo));
    ASSERT_EQ(d.clouds->requested.size(), 1u);
    EXPECT_EQ(d.clouds->requested[0].samples,
              roundedSampleCount(SamplingMethod::QuasiMonteCarlo, 3000));
    d.send(Stop{});
    d.send(byParameters(10000));
    expectError(d, ErrorCode::LimitExceeded, "this server builds at most 5000 (--max-samples)");
    expectClosed(d, "limit");
}

TEST(StreamMachine, AStreamNamingAnotherVolumeIsABadRequest) {
    MachineDriver d;
    d.greet();
    Stream s = byParameters(1000);
    s.cloud.params->volume = "other";
    d.send(s);
    expectError(d, ErrorCode::BadRequest, "connect to /api/v1/volumes/other/stream");
    expectOpen(d);
}

TEST(StreamMachine, VersionTwoCloudFieldsOnAVersionOneConnectionAreBadMessages) {
    MachineDriver d;
    d.greet(1);
    Stream s = byParameters(1000);
    s.cloud.params->normals = true;
    d.send(s);
    expectError(d, ErrorCode::BadMessage, "cloud fields of protocol version 2");
    expectClosed(d, "bad_request");
    EXPECT_TRUE(d.clouds->requested.empty());
}

TEST(StreamMachine, AFailedBuildIsPreprocessFailedAndTheConnectionStays) {
    MachineDriver d;
    server::CloudStatus failed;
    failed.state = server::CloudStatus::State::Failed;
    failed.error = "the disk is full";
    d.clouds->statuses = {failed};
    d.greet();
    d.send(byParameters(1000));
    expectError(d, ErrorCode::PreprocessFailed, "preprocessing lumpy (method=mc");
    expectError(d, ErrorCode::PreprocessFailed, ") failed: the disk is full");
    expectOpen(d);
}

TEST(StreamMachine, ABusyCacheIsBusyAndTheConnectionStays) {
    MachineDriver d;
    d.clouds->refuse = ErrorCode::Busy;
    d.greet();
    d.send(byParameters(1000));
    expectError(d, ErrorCode::Busy, "the queue is full");
    d.streamTestCloud();
    expectError(d, ErrorCode::Busy, "the queue is full");
    expectOpen(d);
    EXPECT_EQ(d.streamMetric("mcvr_stream_errors_total{code=\"busy\"}"), 2);
}

TEST(StreamMachine, AnIdThatItsParametersNoLongerGiveIsNotFound) {
    MachineDriver d;
    d.greet();
    Stream s = byParameters(1000);
    s.cloud.id = CloudId::fromHex(std::string(31, '0') + "1");
    d.send(s);
    expectError(d, ErrorCode::NotFound, "the volume changed on the server");
    EXPECT_EQ(d.clouds->opens, 0);
}

TEST(StreamMachine, ACacheFileHoldingAnotherCloudIsAnInternalError) {
    MachineDriver d;
    const std::string other(32, 'a');
    d.clouds->files[other] = testCloud().path;
    d.greet();
    Stream s;
    s.cloud.id = CloudId::fromHex(other);
    d.send(s);
    expectError(d, ErrorCode::Internal,
                "the cache file " + testCloud().path.filename().string() + " holds cloud " +
                    testCloud().hash + ", not " + other);
    expectOpen(d);
}

TEST(StreamMachine, AFileThatCannotBeOpenedCannotBeStreamed) {
    MachineDriver d;
    d.clouds->files[testCloud().hash] = testCloud().path.parent_path() / "gone.mcpc";
    d.greet();
    d.streamTestCloud();
    expectError(d, ErrorCode::Internal, "cannot stream the cloud: cannot open");
    expectOpen(d);
}

// ---- first sample and stopping rules ---------------------------------------

// A stream from `firstSample` is refused with `message` and sends nothing.
void expectFirstSampleRefused(uint64_t firstSample, const std::string& message) {
    MachineDriver d;
    d.greet();
    d.streamTestCloud(firstSample);
    expectError(d, ErrorCode::BadRequest, message);
    expectOpen(d);
    EXPECT_TRUE(d.frames().empty());
}

TEST(StreamMachine, AFirstSampleOffAChunkBoundaryIsABadRequest) {
    expectFirstSampleRefused(300, "first_sample 300 is not a chunk boundary of cloud " +
                                      testCloud().hash + " (200000 samples in chunks of 1024)");
}

TEST(StreamMachine, AFirstSamplePastTheEndIsCalledSo) {
    expectFirstSampleRefused(kTestCloudSamples + 1024,
                             "first_sample 201024 is past the end of "
                             "the cloud " +
                                 testCloud().hash + ", which holds 200000 samples");
}

TEST(StreamMachine, AResumeStartsAtItsFirstSample) {
    MachineDriver d;
    d.greet();
    d.streamTestCloud(chunkStart(2));
    const auto frames = d.frames();
    ASSERT_FALSE(frames.empty());
    EXPECT_EQ(frames[0].header.firstChunk, 2u);
    EXPECT_EQ(frames[0].header.firstSample, chunkStart(2));
    d.streamToTheEnd();
    d.expectDone(DoneReason::EndOfCloud, kTestCloudSamples);
    EXPECT_TRUE(d.logHas("\"first_sample\":768"));
}

TEST(StreamMachine, AStreamFromTheEndOfTheCloudSendsNoFrame) {
    MachineDriver d;
    d.greet();
    d.streamTestCloud(kTestCloudSamples);
    d.expectDone(DoneReason::EndOfCloud, kTestCloudSamples);
    EXPECT_TRUE(d.frames().empty());
}

TEST(StreamMachine, TheStreamEndsAtTheBudgetRoundedUpToAWholeChunk) {
    MachineDriver d;
    d.greet();
    d.streamTestCloud(0, SampleCountStop{1000});
    ASSERT_EQ(d.count<CloudDescription>(), 1u);
    EXPECT_EQ(std::get<CloudDescription>(d.texts()[1]).endSample, chunkStart(3));
    d.streamToTheEnd();
    d.expectDone(DoneReason::StopRuleMet, chunkStart(3));
    EXPECT_EQ(d.streamMetric("mcvr_streams_done_total{reason=\"stop_rule\"}"), 1);
}

TEST(StreamMachine, SetStopMovesTheEndButNeverBeforeWhatWasSent) {
    MachineDriver d;
    d.greet();
    d.streamTestCloud();
    ASSERT_EQ(d.frames().size(), 2u);  // the window, unacknowledged
    d.send(SetStop{SampleCountStop{1}});
    d.expectDone(DoneReason::StopRuleMet, chunkStart(2));
}

TEST(StreamMachine, SetStopDuringTheBuildTakesEffectWhenTheCloudIsReady) {
    MachineDriver d;
    d.clouds->checkTestCloud();
    d.greet();
    d.streamTestCloud();
    d.send(SetStop{SampleCountStop{3000}});
    d.clouds->offerTestCloud();
    d.advance(100ms);
    ASSERT_EQ(d.count<CloudDescription>(), 1u);
    for (const auto& m : d.texts()) {
        if (const auto* cloud = std::get_if<CloudDescription>(&m)) {
            EXPECT_EQ(cloud->endSample, chunkStart(5));
        }
    }
}

// ---- pause, resume, stop ------------------------------------------------------

TEST(StreamMachine, PauseHoldsFramesUntilResume) {
    MachineDriver d;
    d.greet();
    d.streamTestCloud();
    d.send(Pause{});
    d.ackFrames();
    d.advance(1s);
    EXPECT_EQ(d.frames().size(), 2u);
    d.send(Resume{});
    EXPECT_EQ(d.frames().size(), 4u);
}

TEST(StreamMachine, PausedBeforeTheCloudIsReadyNoFrameComesAndStopEndsAtTheFirstSample) {
    MachineDriver d;
    d.clouds->checkTestCloud();
    d.greet();
    d.streamTestCloud(chunkStart(1));
    d.send(Pause{});
    d.clouds->offerTestCloud();
    d.advance(100ms);
    EXPECT_EQ(d.count<CloudDescription>(), 1u);
    EXPECT_TRUE(d.frames().empty());
    d.send(Stop{});
    d.expectDone(DoneReason::Stopped, chunkStart(1));
}

TEST(StreamMachine, StopEndsTheStreamAfterTheFramesSent) {
    MachineDriver d;
    d.greet();
    d.streamTestCloud();
    d.send(Stop{});
    d.expectDone(DoneReason::Stopped, chunkStart(2));
    d.ackFrames();  // frames already sent are still acknowledged
    EXPECT_EQ(d.count<ErrorMessage>(), 0u);
    EXPECT_EQ(d.frames().size(), 2u);
    EXPECT_EQ(d.streamMetric("mcvr_streams_done_total{reason=\"stopped\"}"), 1);
}

TEST(StreamMachine, StopDuringTheBuildEndsAtTheFirstSample) {
    MachineDriver d;
    d.clouds->statuses = {building("sample", 0.5)};
    d.greet();
    d.send(byParameters(1000));
    d.send(Stop{});
    d.expectDone(DoneReason::Stopped, 0);
    d.advance(1s);
    EXPECT_EQ(d.clouds->requested.size(), 1u) << "no more polls once the stream ended";
}

TEST(StreamMachine, AStopThatCrossesDoneIsNoError) {
    MachineDriver d;
    d.greet();
    d.streamTestCloud(0, SampleCountStop{1});
    ASSERT_TRUE(d.last<Done>());
    const size_t before = d.received.size();
    d.send(Stop{});
    EXPECT_EQ(d.received.size(), before);
    d.send(Pause{});
    expectError(d, ErrorCode::BadRequest, "\"pause\" with no stream running");
}

TEST(StreamMachine, StreamControlsWithNoStreamAreBadRequests) {
    const ClientMessage controls[] = {Pause{}, Resume{}, SetStop{SampleCountStop{1}}, Stop{}};
    for (const auto& m : controls) {
        MachineDriver d;
        d.greet();
        d.send(m);
        const std::string type(messageType(m));
        expectError(d, ErrorCode::BadRequest, type + "\" with no stream running");
        expectOpen(d);
    }
}

TEST(StreamMachine, AStreamWhileOneRunsIsABadRequest) {
    MachineDriver d;
    d.greet();
    d.streamTestCloud();
    d.streamTestCloud();
    expectError(d, ErrorCode::BadRequest, "\"stream\" while a stream is running");
    expectOpen(d);
}

TEST(StreamMachine, ANewStreamAfterDoneContinuesTheFrameSequence) {
    MachineDriver d;
    d.greet();
    d.streamTestCloud(0, SampleCountStop{1000});
    d.streamToTheEnd();
    const size_t first = d.frames().size();
    d.streamTestCloud(0, SampleCountStop{1000});
    d.streamToTheEnd();
    const auto frames = d.frames();
    ASSERT_EQ(frames.size(), 2 * first);
    EXPECT_EQ(frames[first].header.sequence, first);
    EXPECT_EQ(frames[first].header.firstSample, 0u);
    EXPECT_EQ(d.count<Done>(), 2u);
    EXPECT_EQ(d.metrics.started, 2u);
}

// ---- frame sizing -------------------------------------------------------------

/// Acknowledges frames as a link of `bytesPerSecond` (and a client that
/// adds them at once) delivers them, one after the other, until done.
void deliverOverALink(MachineDriver& d, double bytesPerSecond) {
    std::vector<std::pair<uint64_t, MachineDriver::Clock::time_point>> arrivals;
    auto linkFree = d.now;
    size_t seen = 0;
    for (int i = 0; i < 10000 && !d.last<Done>(); ++i) {
        const auto frames = d.frames();
        for (; seen < frames.size(); ++seen) {
            const double bytes = double(kFrameHeaderBytes + frames[seen].payload.size());
            linkFree = std::max(linkFree, d.now) +
                       std::chrono::duration_cast<MachineDriver::Clock::duration>(
                           std::chrono::duration<double>(bytes / bytesPerSecond));
            arrivals.emplace_back(frames[seen].header.sequence, linkFree);
        }
        ASSERT_FALSE(arrivals.empty()) << "no frame in flight and no done";
        d.now = arrivals.front().second;
        d.send(Ack{arrivals.front().first, 0, 0});
        arrivals.erase(arrivals.begin());
    }
}

// Greets and asks for the test cloud with the request as `edit` changes it.
template <class Edit>
void requestTestCloud(MachineDriver& d, Edit edit) {
    d.greet();
    Stream s = testCloudRequest();
    edit(s);
    d.send(s);
}

TEST(StreamMachine, FramesStartAtOneChunkAndGrowToGoodputTimesTheInterval) {
    MachineDriver d;
    requestTestCloud(d, [](Stream& s) { s.targetIntervalMs = 50; });
    constexpr double kLink = 1e6;  // bytes a second
    deliverOverALink(d, kLink);
    ASSERT_TRUE(d.last<Done>());
    const auto frames = d.frames();
    ASSERT_GT(frames.size(), 10u);
    EXPECT_EQ(frames[0].header.chunkCount, 1u) << "the first frame is one chunk";
    const double chunkBytes = double(testCloudChunks(5, 1).size());
    double largest = 0;
    for (size_t i = 0; i + 1 < frames.size(); ++i) {
        const double bytes = double(kFrameHeaderBytes + frames[i].payload.size());
        if (i > 0) {
            EXPECT_LE(bytes, 4 * largest + chunkBytes) << "frame " << i << " grew too fast";
        }
        largest = std::max(largest, bytes);
        if (i >= 8) {  // the estimate has settled; the last frame is what remains
            EXPECT_NEAR(bytes, kLink * 0.050, 0.25 * kLink * 0.050) << "frame " << i;
        }
    }
}

TEST(StreamMachine, NoFramePayloadExceedsTheClientsCap) {
    MachineDriver d;
    requestTestCloud(d, [](Stream& s) { s.maxFrameBytes = 20000; });
    d.streamToTheEnd();
    ASSERT_TRUE(d.last<Done>());
    uint32_t most = 0;
    for (const auto& f : d.frames()) {
        EXPECT_LE(f.payload.size(), 20000u);
        most = std::max(most, f.header.chunkCount);
    }
    EXPECT_EQ(most, 3u) << "three 6160-byte chunks fit the cap, four do not";
}

TEST(StreamMachine, AChunkLargerThanTheFrameCapIsLimitExceeded) {
    StreamLimits l;
    l.streamMaxFrameBytes = 4096;
    MachineDriver d(l);
    d.greet();
    d.streamTestCloud();
    d.ackFrames();
    const uint64_t bytes = testCloudChunks(2, 1).size();
    expectError(d, ErrorCode::LimitExceeded,
                "chunk 2 of cloud " + testCloud().hash + " is " + std::to_string(bytes) +
                    " bytes, more than the frame payload cap of 4096");
    expectClosed(d, "limit");
    EXPECT_EQ(d.frames().size(), 2u);
}

// ---- deadlines ----------------------------------------------------------------

TEST(StreamMachine, NoHelloWithinTheIdleTimeoutIsATimeout) {
    MachineDriver d(idleTimeoutOf2s());
    d.accept();
    d.advance(2s);
    EXPECT_TRUE(d.received.empty());
    d.advance(1ms);
    expectError(d, ErrorCode::Timeout, "no \"hello\" within 2.000000 s of the upgrade");
    expectClosed(d, "timeout");
}

TEST(StreamMachine, NoAckWithinTheIdleTimeoutIsATimeout) {
    MachineDriver d(idleTimeoutOf2s());
    d.greet();
    d.streamTestCloud();
    expectTimeoutJustAfter2s(d, "no \"ack\" for 2.000000 s while frames were unacknowledged");
    expectClosed(d, "timeout");
}

TEST(StreamMachine, TheAckDeadlineStartsAtTheFirstFrameAfterAQuietSpell) {
    MachineDriver d(idleTimeoutOf2s());
    d.greet();
    d.streamTestCloud();
    d.send(Pause{});
    d.ackFrames();
    d.advance(1500ms);  // paused, nothing unacknowledged: no ack deadline runs
    d.send(Resume{});
    expectTimeoutJustAfter2s(d, "no \"ack\"");
}

TEST(StreamMachine, NoStreamAfterHelloForTheIdleTimeoutIsATimeout) {
    MachineDriver d(idleTimeoutOf2s());
    d.greet();
    expectTimeoutJustAfter2s(d, "no stream running for 2 s");
    expectClosed(d, "timeout");
}

TEST(StreamMachine, MessagesThatStartNoStreamDoNotPutTheIdleTimeoutOff) {
    MachineDriver d(idleTimeoutOf2s());
    d.greet();
    d.advance(1500ms);
    d.send(Hello{});  // answered with an error, and no activity
    d.advance(501ms);
    ASSERT_TRUE(d.error());
    EXPECT_EQ(d.error()->code, ErrorCode::Timeout);
}

TEST(StreamMachine, TheIdleTimeoutStartsAgainWhenAStreamEnds) {
    MachineDriver d(idleTimeoutOf2s());
    d.greet();
    d.advance(1500ms);
    d.streamTestCloud(0, SampleCountStop{1});
    d.ackFrames();
    ASSERT_TRUE(d.last<Done>());
    d.advance(1500ms);
    EXPECT_EQ(d.count<ErrorMessage>(), 0u) << "the stream ended 1.5 s ago, not 3 s";
    d.advance(501ms);
    expectError(d, ErrorCode::Timeout, "no stream running for 2 s");
}

TEST(StreamMachine, AStreamPausedWithEverythingAcknowledgedTimesOut) {
    MachineDriver d(idleTimeoutOf2s());
    d.greet();
    d.streamTestCloud();
    d.send(Pause{});
    d.ackFrames();
    d.advance(2001ms);
    expectError(d, ErrorCode::Timeout, "the stream paused for 2 s");
    expectClosed(d, "timeout");
}

TEST(StreamMachine, AWriteThatDoesNotFinishInTheWriteTimeoutDropsTheConnection) {
    MachineDriver d({}, 1s);
    d.accept();
    d.reading = false;
    d.send(Hello{});
    ASSERT_TRUE(d.inFlight);
    d.advance(1s);
    EXPECT_FALSE(d.dropped);
    d.advance(1ms);
    ASSERT_TRUE(d.dropped);
    EXPECT_EQ(d.dropped->reason, "timeout");
    EXPECT_FALSE(d.closeStarted) << "no close handshake behind a write that does not end";
    EXPECT_TRUE(d.logHas("a write did not finish within the write timeout"));
}

// ---- the queue, the server's stop, fault injection ----------------------------

TEST(StreamMachine, AClientThatDoesNotReadItsMessagesIsDroppedAtTheQueueCap) {
    MachineDriver d;
    d.greet();
    d.streamTestCloud();
    d.reading = false;
    // Each bad ack is answered by an error that does not close; the first
    // is in flight, the rest wait. 64 beyond the window of 2 may wait.
    for (int i = 0; i < 66; ++i) d.send(Ack{999, 0, 0});
    EXPECT_FALSE(d.dropped);
    d.send(Ack{999, 0, 0});
    ASSERT_TRUE(d.dropped);
    EXPECT_EQ(d.dropped->reason, "limit");
    EXPECT_EQ(d.dropped->detail, "the client does not read its messages (64 waiting)");
    EXPECT_TRUE(d.logHas("the client does not read its messages"));
    EXPECT_EQ(d.closedFor("limit"), 1);
}

TEST(StreamMachine, TheServersStopSaysWhereToResumeAndCloses) {
    MachineDriver d;
    d.greet();
    d.streamTestCloud();
    d.stop();
    expectError(d, ErrorCode::ShuttingDown,
                "the server is shutting down: reconnect later from sample " +
                    std::to_string(chunkStart(2)));
    expectClosed(d, "shutdown");
}

TEST(StreamMachine, AStopBeforeTheUpgradeIsDoneWaitsForIt) {
    MachineDriver d;
    d.stop();
    EXPECT_EQ(d.writesAsked, 0);
    d.accept();
    expectError(d, ErrorCode::ShuttingDown, "reconnect later from sample 0");
    expectClosed(d, "shutdown");
}

TEST(StreamMachine, AStopWhileClosingChangesNothing) {
    MachineDriver d;
    d.answersClose = false;
    d.greet();
    d.binary("x");
    const size_t before = d.received.size();
    d.stop();
    EXPECT_EQ(d.received.size(), before);
    d.closeDone();
    ASSERT_TRUE(d.dropped);
    EXPECT_EQ(d.dropped->reason, "bad_request");
}

TEST(StreamMachine, DropAfterFramesDropsTheConnectionWithoutAClose) {
    StreamLimits l;
    l.dropStreamAfterFrames = 3;
    MachineDriver d(l);
    d.greet();
    d.streamTestCloud();
    d.streamToTheEnd();
    ASSERT_TRUE(d.dropped);
    EXPECT_EQ(d.dropped->reason, "fault");
    EXPECT_FALSE(d.closeStarted);
    EXPECT_EQ(d.metrics.frames, 3u);
    EXPECT_TRUE(d.logHas("dropped after 3 frames (dropStreamAfterFrames)"));
}

// ---- transport failures and lifetime ------------------------------------------

TEST(StreamMachine, TransportFailuresCloseForTheirReasons) {
    using Kind = MachineDriver::Kind;
    using Op = MachineDriver::Operation;
    const struct {
        Kind kind;
        Op operation;
        std::string message, reason, detail;
    } cases[] = {
        {Kind::Timeout, Op::Read, "", "timeout",
         "the client was silent past the idle timeout (read)"},
        {Kind::TooBig, Op::Read, "", "limit", "a message over 1048576 bytes"},
        {Kind::PeerGone, Op::Read, "", "client", ""},
        {Kind::PeerGone, Op::Write, "", "client", ""},
        {Kind::Closed, Op::Read, "", "done", ""},
        {Kind::Other, Op::Write, "Broken things", "error", "write: Broken things"},
        {Kind::Other, Op::Upgrade, "bad handshake", "error", "upgrade: bad handshake"},
    };
    for (const auto& c : cases) {
        SCOPED_TRACE(c.reason + " " + c.detail);
        MachineDriver d;
        if (c.operation != Op::Upgrade) d.greet();
        d.fail(c.kind, c.operation, c.message);
        ASSERT_TRUE(d.dropped);
        EXPECT_EQ(d.dropped->reason, c.reason);
        EXPECT_EQ(d.dropped->detail, c.detail);
        EXPECT_EQ(d.closedFor(c.reason), 1);
        EXPECT_EQ(d.logHas("\"event\":\"connection\""), !c.detail.empty());
        EXPECT_FALSE(d.closeStarted);
        const size_t before = d.received.size();
        d.advance(1h);
        d.stop();
        EXPECT_EQ(d.received.size(), before) << "nothing after the drop";
    }
}

TEST(StreamMachine, AFailureDuringTheCloseKeepsTheClosesReason) {
    using Kind = MachineDriver::Kind;
    for (const Kind kind : {Kind::Closed, Kind::PeerGone, Kind::Timeout, Kind::Other}) {
        MachineDriver d;
        d.answersClose = false;
        d.accept();
        d.send(Hello{99, "x"});  // answered, then closed
        ASSERT_TRUE(d.closeStarted);
        d.fail(kind, MachineDriver::Operation::Read, "reset");
        ASSERT_TRUE(d.dropped);
        EXPECT_EQ(d.dropped->reason, "bad_request");
        EXPECT_EQ(d.closedFor("bad_request"), 1);
    }
}

TEST(StreamMachine, TheMachineCountsItsConnectionWhileItLives) {
    MachineDriver d;
    EXPECT_EQ(d.connections.connectionsOpen, 1);
    EXPECT_EQ(d.metrics.sessionsOpen, 1);
    d.greet();
    d.reading = false;
    d.streamTestCloud();  // the cloud message in flight, two frames behind it
    const int64_t frames = int64_t(2 * kFrameHeaderBytes + testCloudChunks(0, 2).size());
    EXPECT_EQ(d.metrics.queuedBytes, frames);
    EXPECT_EQ(d.metrics.queuedBytesPeak, frames);
    d.machine.reset();
    EXPECT_EQ(d.connections.connectionsOpen, 0);
    EXPECT_EQ(d.metrics.sessionsOpen, 0);
    EXPECT_EQ(d.metrics.queuedBytes, 0) << "frames never written leave the metric";
}

}  // namespace
}  // namespace mcvr::test
