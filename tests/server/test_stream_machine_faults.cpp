// The stream's protocol machine under faults, in memory: messages cut short,
// connections reset mid-exchange, a peer that stops reading, the server
// stopping while a frame is written, acknowledgements out of order, and the
// clock jumping past every deadline.

#include <gtest/gtest.h>

#include "core/cloud/chunk_schedule.h"
#include "tests/server/stream_machine_driver.h"

namespace mcvr::test {
namespace {

using namespace protocol;
using namespace std::chrono_literals;
using server::StreamLimits;
using Kind = MachineDriver::Kind;
using Operation = MachineDriver::Operation;

uint64_t chunkStart(uint64_t chunk) {
    return firstSampleOfChunk(testCloud().header, chunk);
}

/// A resuming client's request: the cloud by id and parameters.
Stream resumeRequest() {
    Stream s = testCloudRequest();
    s.cloud.params = protocol::CloudParams{"lumpy", 1000};
    s.stop = SampleCountStop{5000};
    return s;
}

std::string streamRequest() {
    return serialize(ClientMessage{resumeRequest()});
}

// ---- short reads ----------------------------------------------------------------

// A WebSocket message arrives whole or not at all; what a broken peer cuts
// short is a malformed message, which closes the connection before
// anything of the request is acted on.
TEST(StreamMachineFaults, EveryCutOfARequestIsABadMessageActedOnInNoPart) {
    const std::string whole = streamRequest();
    for (size_t cut = 0; cut < whole.size(); ++cut) {
        SCOPED_TRACE(cut);
        MachineDriver d;
        d.greet();
        d.text(whole.substr(0, cut));
        const auto e = d.error();
        ASSERT_TRUE(e);
        EXPECT_EQ(e->code, ErrorCode::BadMessage);
        ASSERT_TRUE(d.dropped);
        EXPECT_EQ(d.dropped->reason, "bad_request");
        EXPECT_TRUE(d.clouds->requested.empty());
        EXPECT_EQ(d.clouds->opens, 0);
    }
    MachineDriver d;
    d.greet();
    d.text(whole);
    EXPECT_EQ(d.count<CloudDescription>(), 1u);
}

TEST(StreamMachineFaults, AMessageSplitInTwoIsOneBadMessageAndTheRestIsIgnored) {
    const std::string whole = streamRequest();
    MachineDriver d;
    d.answersClose = false;
    d.greet();
    d.text(whole.substr(0, whole.size() / 2));
    d.text(whole.substr(whole.size() / 2));
    EXPECT_EQ(d.count<ErrorMessage>(), 1u);
    EXPECT_EQ(d.count<CloudDescription>(), 0u);
    EXPECT_EQ(d.streamMetric("mcvr_stream_errors_total{code=\"bad_message\"}"), 1);
}

TEST(StreamMachineFaults, TruncatedHelloIsABadMessageEvenBeforeHello) {
    const std::string hello = serialize(ClientMessage{Hello{}});
    MachineDriver d;
    d.accept();
    d.text(hello.substr(0, hello.size() - 1));
    ASSERT_TRUE(d.error());
    EXPECT_EQ(d.error()->code, ErrorCode::BadMessage);
    EXPECT_FALSE(d.last<Welcome>());
}

// ---- resets -----------------------------------------------------------------------

TEST(StreamMachineFaults, AResetMidFrameDropsTheConnectionAndItsQueuedFrames) {
    MachineDriver d;
    d.greet();
    d.reading = false;
    d.streamTestCloud();
    d.completeWrite();  // the cloud message; frame 0 is now in flight, frame 1 waits
    ASSERT_TRUE(d.inFlight && d.inFlight->frame);
    d.fail(Kind::PeerGone, Operation::Write);
    ASSERT_TRUE(d.dropped);
    EXPECT_EQ(d.dropped->reason, "client");
    EXPECT_FALSE(d.logHas("\"event\":\"connection\"")) << "a client that left is no news";
    EXPECT_EQ(d.metrics.frames, 0u) << "no frame was written";
    d.advance(1h);
    EXPECT_EQ(d.writesAsked, 3) << "nothing is written after the reset";
    d.machine.reset();
    EXPECT_EQ(d.metrics.queuedBytes, 0);
    EXPECT_EQ(d.connections.connectionsOpen, 0);
}

TEST(StreamMachineFaults, AResetDuringTheBuildStopsPollingTheCache) {
    MachineDriver d;
    d.clouds->statuses = {building("sample", 0.1), building("sample", 0.5)};
    d.greet();
    d.send(resumeRequest());
    const size_t polls = d.clouds->requested.size();
    ASSERT_GE(polls, 1u);
    d.fail(Kind::PeerGone, Operation::Read);
    d.advance(1s);
    EXPECT_EQ(d.clouds->requested.size(), polls);
    EXPECT_EQ(d.dropped->reason, "client");
}

TEST(StreamMachineFaults, AResetDuringTheCloseKeepsTheClosesReason) {
    MachineDriver d;
    d.answersClose = false;
    d.greet();
    d.streamTestCloud();
    d.stop();
    ASSERT_TRUE(d.closeStarted);
    d.fail(Kind::PeerGone, Operation::Read);
    ASSERT_TRUE(d.dropped);
    EXPECT_EQ(d.dropped->reason, "shutdown");
    EXPECT_TRUE(d.logHas("\"closed\":\"shutdown\""));
}

// ---- a peer that stops reading ----------------------------------------------------

TEST(StreamMachineFaults, APeerThatStopsReadingIsDroppedAtTheWriteTimeout) {
    StreamLimits l;
    l.streamIdleTimeout = 1s;
    MachineDriver d(l, 3s);
    d.greet();
    d.streamTestCloud();
    d.ackFrames();
    d.reading = false;
    d.ackFrames();  // frame 2 goes out and never arrives
    ASSERT_TRUE(d.inFlight);
    // The ack deadline passes first: its error waits behind the stalled write.
    d.advance(1001ms);
    EXPECT_TRUE(!d.dropped && !d.closeStarted);
    for (int i = 0; i < 19; ++i) d.advance(100ms);
    EXPECT_FALSE(d.dropped);
    d.advance(100ms);
    ASSERT_TRUE(d.dropped);
    EXPECT_EQ(d.dropped->reason, "timeout");
    EXPECT_EQ(d.dropped->detail, "a write did not finish within the write timeout");
    EXPECT_FALSE(d.closeStarted);
    EXPECT_EQ(d.streamMetric("mcvr_stream_errors_total{code=\"timeout\"}"), 1);
}

TEST(StreamMachineFaults, APeerThatStopsReadingKeepsItsFrameInFlightPastTheQueueCap) {
    MachineDriver d;
    d.greet();
    d.reading = false;
    d.dropFailsWrites = false;  // the frame's write ends after all, once dropped
    d.streamTestCloud();
    d.completeWrite();  // the cloud message
    const auto frame = d.inFlight;
    ASSERT_TRUE(frame && frame->frame);
    for (int i = 0; i < 100 && !d.dropped; ++i) d.send(Ack{999, 0, 0});
    ASSERT_TRUE(d.dropped);
    EXPECT_EQ(d.dropped->reason, "limit");
    EXPECT_EQ(d.inFlight, frame) << "the write in flight keeps its message";
    EXPECT_EQ(d.metrics.queuedBytes, int64_t(frame->frameBytes()));
    d.completeWrite();
    EXPECT_EQ(d.metrics.frames, 1u);
    EXPECT_EQ(d.metrics.queuedBytes, 0);
    EXPECT_EQ(d.writesAsked, 3) << "welcome, cloud, frame 0";
}

// ---- the server stopping mid-frame --------------------------------------------------

TEST(StreamMachineFaults, AServerStopMidFrameWritesTheQueuedFramesThenSaysShuttingDown) {
    MachineDriver d;
    d.greet();
    d.reading = false;
    d.streamTestCloud();
    d.completeWrite();  // the cloud message
    ASSERT_TRUE(d.inFlight && d.inFlight->frame);
    d.stop();
    d.send(Ack{0, 0, 0});  // what the client says now changes nothing
    d.completeWrite();     // frame 0
    d.completeWrite();     // frame 1
    EXPECT_FALSE(d.closeStarted);
    d.completeWrite();  // the error
    EXPECT_TRUE(d.closeStarted);
    ASSERT_TRUE(d.dropped);
    EXPECT_EQ(d.dropped->reason, "shutdown");
    ASSERT_EQ(d.frames().size(), 2u);
    const auto e = d.error();
    ASSERT_TRUE(e);
    EXPECT_EQ(e->code, ErrorCode::ShuttingDown);
    EXPECT_NE(e->message.find("from sample " + std::to_string(chunkStart(2))), std::string::npos);
}

TEST(StreamMachineFaults, AServerStopDuringTheBuildSaysShuttingDownFromTheStart) {
    MachineDriver d;
    d.clouds->statuses = {building("scan", 0.2)};
    d.greet();
    d.send(resumeRequest());
    d.stop();
    ASSERT_TRUE(d.error());
    EXPECT_NE(d.error()->message.find("from sample 0"), std::string::npos);
    d.stop();  // a second stop while closing
    EXPECT_EQ(d.count<ErrorMessage>(), 1u);
}

// ---- acknowledgements ---------------------------------------------------------------

TEST(StreamMachineFaults, AcksOutOfOrderOrRepeatedChangeNothing) {
    StreamLimits l;
    l.streamMaxUnackedFrames = 4;
    MachineDriver d(l);
    d.greet();
    d.streamTestCloud();
    ASSERT_EQ(d.frames().size(), 4u);
    d.send(Ack{2, 0, 0});  // covers 0 .. 2
    EXPECT_EQ(d.frames().size(), 7u);
    d.send(Ack{1, 0, 0});
    d.send(Ack{2, 0, 0});
    d.send(Ack{0, 0, 0});
    EXPECT_EQ(d.frames().size(), 7u);
    EXPECT_EQ(d.count<ErrorMessage>(), 0u);
    EXPECT_EQ(d.metrics.unackedFramesPeak, 4u);
}

TEST(StreamMachineFaults, AStaleAckDoesNotPutTheAckDeadlineOff) {
    StreamLimits l;
    l.streamIdleTimeout = 30s;
    MachineDriver d(l);
    d.greet();
    d.streamTestCloud();
    d.send(Ack{0, 0, 0});
    d.advance(20s);
    d.send(Ack{0, 0, 0});  // repeated, 20 s later
    d.advance(10s);
    EXPECT_EQ(d.count<ErrorMessage>(), 0u);
    d.advance(1ms);
    ASSERT_TRUE(d.error());
    EXPECT_EQ(d.error()->code, ErrorCode::Timeout);
}

TEST(StreamMachineFaults, TheAckDeadlineRunsPastDoneWhileFramesAreUnacknowledged) {
    StreamLimits l;
    l.streamIdleTimeout = 2s;
    MachineDriver d(l);
    d.greet();
    d.streamTestCloud(0, SampleCountStop{1});
    ASSERT_TRUE(d.last<Done>());
    d.advance(2001ms);
    ASSERT_TRUE(d.error());
    EXPECT_EQ(d.error()->code, ErrorCode::Timeout);
}

TEST(StreamMachineFaults, AnAckForAFrameNotSentIsABadRequestAndTheStreamGoesOn) {
    MachineDriver d;
    d.greet();
    d.streamTestCloud();
    d.send(Ack{2, 0, 0});
    ASSERT_TRUE(d.error());
    EXPECT_EQ(d.error()->code, ErrorCode::BadRequest);
    EXPECT_EQ(d.error()->message, "ack of frame 2, but 2 frames were sent");
    EXPECT_FALSE(d.closeStarted);
    d.send(Ack{1, 0, 0});
    EXPECT_EQ(d.frames().size(), 4u);
}

TEST(StreamMachineFaults, AnAckBeforeAnyFrameIsABadRequest) {
    MachineDriver d;
    d.greet();
    d.send(Ack{0, 0, 0});
    ASSERT_TRUE(d.error());
    EXPECT_EQ(d.error()->message, "ack of frame 0, but 0 frames were sent");
}

// ---- the clock jumping past each deadline -------------------------------------------

TEST(StreamMachineFaults, AJumpPastTheHelloDeadlineTimesOutOnce) {
    MachineDriver d;
    d.accept();
    d.advance(24h);
    d.advance(24h);
    EXPECT_EQ(d.count<ErrorMessage>(), 1u);
    EXPECT_EQ(d.error()->code, ErrorCode::Timeout);
    EXPECT_EQ(d.dropped->reason, "timeout");
}

// Two jumps of a day past a deadline: one timeout error, and the close begun.
void expectOneTimeoutForTwoJumps(MachineDriver& d) {
    d.advance(24h);
    d.advance(24h);
    EXPECT_EQ(d.count<ErrorMessage>(), 1u);
    EXPECT_EQ(d.error()->code, ErrorCode::Timeout);
    EXPECT_TRUE(d.closeStarted);
}

TEST(StreamMachineFaults, AJumpPastTheAckDeadlineTimesOutOnce) {
    MachineDriver d;
    d.answersClose = false;
    d.greet();
    d.streamTestCloud();
    expectOneTimeoutForTwoJumps(d);
}

TEST(StreamMachineFaults, AJumpPastTheWriteAndAckDeadlinesDropsWithoutAnError) {
    MachineDriver d;
    d.greet();
    d.reading = false;
    d.streamTestCloud();
    d.advance(24h);
    ASSERT_TRUE(d.dropped);
    EXPECT_EQ(d.dropped->reason, "timeout");
    EXPECT_EQ(d.dropped->detail, "a write did not finish within the write timeout");
    EXPECT_EQ(d.count<ErrorMessage>(), 0u);
}

TEST(StreamMachineFaults, AJumpPastTheIdleTimeoutAfterHelloTimesOutOnce) {
    MachineDriver d;
    d.answersClose = false;
    d.greet();
    expectOneTimeoutForTwoJumps(d);
}

TEST(StreamMachineFaults, AJumpPastTheIdleTimeoutAfterDoneTimesOut) {
    MachineDriver d;
    d.greet();
    d.streamTestCloud();
    d.streamToTheEnd();
    d.expectDone(DoneReason::EndOfCloud, kTestCloudSamples);
    EXPECT_EQ(d.count<ErrorMessage>(), 0u);
    d.advance(24h);
    ASSERT_TRUE(d.error());
    EXPECT_EQ(d.error()->code, ErrorCode::Timeout);
}

TEST(StreamMachineFaults, AJumpDuringTheBuildTellsTheNextProgressAtOnce) {
    MachineDriver d;
    d.clouds->statuses = {building("sample", 0.1), building("sample", 0.2),
                          building("sample", 0.3)};
    d.greet();
    d.send(resumeRequest());
    d.advance(100ms);  // 0.2 comes too soon
    d.advance(24h);    // 0.3 comes long after
    std::vector<double> told;
    for (const auto& m : d.texts()) {
        if (const auto* p = std::get_if<Progress>(&m)) told.push_back(p->fraction);
    }
    EXPECT_EQ(told, (std::vector<double>{0.1, 0.3}));
    EXPECT_FALSE(d.dropped);
}

}  // namespace
}  // namespace mcvr::test
