// A residual cloud's stream (protocol version 3): the preview frame
// (version 4) and the coarse frame first, counted like every frame, then
// the chunks; a resume without them; a version-3 connection given the
// plain section and no preview; older connections told to upgrade; a cloud by parameters whose fit
// is a scan; a target error met at the residual's budget; a cloud's preview made once for all its
// streams.

#include <gtest/gtest.h>

#include <sstream>

#include "core/cloud/chunk_schedule.h"
#include "core/cloud/cloud_format.h"
#include "core/cloud/coarse_preview.h"
#include "core/cloud/coarse_section.h"
#include "core/sampling/residual_preprocess.h"
#include "core/util/error.h"
#include "server/stream/preview_cache.h"
#include "tests/server/stream_machine_driver.h"

namespace mcvr::test {
namespace {

using namespace protocol;

struct ResidualTestCloud {
    std::filesystem::path path;
    CloudHeader header;
    std::string hash;
    CoarseGrid coarse;
};

const ResidualTestCloud& residualCloud() {
    static TempDir dir;
    static const ResidualTestCloud cloud = [] {
        const auto volume = makeLumpyVolume(12, 10, 8);
        PreprocessOptions options;
        options.samples = 50000;
        options.chunkSamples = 1024;
        options.chunkSchedule = {256, 512};
        const ResidualCloud rc = preprocessResidual(*volume, options, 2);
        const std::string hash = rc.cloud.header().contentHash();
        const auto path = dir / (hash + ".mcpc");
        saveCloud(path, rc.cloud, {}, &rc.coarse);
        return ResidualTestCloud{path, CloudReader(path).header(), hash, rc.coarse};
    }();
    return cloud;
}

Stream residualRequest(uint64_t firstSample = 0, StopRule stop = SampleCountStop{kMaxSamples}) {
    Stream s;
    s.cloud.id = CloudId::fromHex(residualCloud().hash);
    s.firstSample = firstSample;
    s.stop = stop;
    return s;
}

// Offers the residual cloud, greets in `version` and sends `request`.
void askForResidualCloud(MachineDriver& d, int64_t version = kProtocolVersion,
                         const Stream& request = residualRequest()) {
    d.clouds->files[residualCloud().hash] = residualCloud().path;
    d.greet(version);
    d.send(request);
}

// Every frame of the whole residual cloud streamed to a client of `version`.
std::vector<MachineDriver::Frame> wholeResidualStream(MachineDriver& d, int64_t version) {
    askForResidualCloud(d, version);
    d.streamToTheEnd();
    d.expectDone(DoneReason::EndOfCloud, residualCloud().header.sampleCount);
    return d.frames();
}

CoarseGrid coarseOf(const MachineDriver::Frame& frame, const CloudHeader& header) {
    const auto section = coarseSection(header, FrameView{frame.header, frame.payload});
    std::istringstream in(std::string(section.begin(), section.end()));
    return readCoarseSection(in, header, "the coarse frame");
}

TEST(ResidualStream, ThePreviewAndTheCoarseFrameComeFirstThenEveryChunk) {
    const ResidualTestCloud& rc = residualCloud();
    MachineDriver d;
    const auto frames = wholeResidualStream(d, kProtocolVersion);
    ASSERT_GE(frames.size(), 3u);
    EXPECT_EQ(frames[0].header.type, FrameType::Preview);
    const auto preview = previewSection(rc.header, FrameView{frames[0].header, frames[0].payload});
    EXPECT_EQ(std::vector<uint8_t>(preview.begin(), preview.end()),
              encodePreviewSection(rc.header, rc.coarse));
    EXPECT_EQ(frames[1].header.type, FrameType::Coarse);
    EXPECT_EQ(loadLE32(frames[1].payload.data()), kCoarseShuffledMagic);
    EXPECT_EQ(coarseOf(frames[1], rc.header).values, rc.coarse.values);
    uint64_t chunk = 0, sample = 0, bytes = 0;
    for (size_t i = 0; i < frames.size(); ++i) {
        const auto& f = frames[i];
        bytes += kFrameHeaderBytes + f.payload.size();
        EXPECT_EQ(f.header.sequence, i);
        if (i < 2) continue;
        EXPECT_EQ(f.header.type, FrameType::Chunks);
        EXPECT_EQ(f.header.firstChunk, chunk);
        chunk += f.header.chunkCount;
        sample += f.header.sampleCount;
    }
    EXPECT_EQ(chunk, chunkCount(rc.header));
    EXPECT_EQ(sample, rc.header.sampleCount);
    EXPECT_EQ(d.metrics.frames, frames.size());
    EXPECT_EQ(d.metrics.bytes, bytes);
}

// The server makes a cloud's preview once: every stream of it sends the
// bytes the cache holds, the same as a stream without the cache.
TEST(ResidualStream, StreamsOfACloudShareItsPreview) {
    const ResidualTestCloud& rc = residualCloud();
    server::PreviewCache previews;
    MachineDriver first({}, std::chrono::seconds(30), uint64_t(1) << 24, &previews),
        second({}, std::chrono::seconds(30), uint64_t(1) << 24, &previews);
    const auto a = wholeResidualStream(first, kProtocolVersion);
    const auto b = wholeResidualStream(second, kProtocolVersion);
    ASSERT_FALSE(a.empty());
    ASSERT_FALSE(b.empty());
    EXPECT_EQ(previews.size(), 1u);
    EXPECT_EQ(a[0].payload, b[0].payload);
    const auto preview = previewSection(rc.header, FrameView{b[0].header, b[0].payload});
    EXPECT_EQ(std::vector<uint8_t>(preview.begin(), preview.end()),
              encodePreviewSection(rc.header, rc.coarse));
}

TEST(PreviewCache, MakesEachPreviewOnceAndKeepsTheRecentlyUsed) {
    server::PreviewCache cache(2);
    int made = 0;
    const auto maker = [&made](uint8_t byte) {
        return [&made, byte] {
            ++made;
            return std::vector<uint8_t>{byte};
        };
    };
    EXPECT_EQ(*cache.get("a", maker(1)), std::vector<uint8_t>{1});
    EXPECT_EQ(*cache.get("a", maker(9)), std::vector<uint8_t>{1});
    EXPECT_EQ(made, 1);
    cache.get("b", maker(2));
    cache.get("a", maker(9));  // a used last: b goes when c comes
    cache.get("c", maker(3));
    EXPECT_EQ(cache.size(), 2u);
    EXPECT_EQ(made, 3);
    EXPECT_EQ(*cache.get("a", maker(9)), std::vector<uint8_t>{1});
    EXPECT_EQ(*cache.get("b", maker(4)), std::vector<uint8_t>{4});
    EXPECT_EQ(made, 4);
    // A failure passes through and leaves nothing held.
    EXPECT_THROW(cache.get("d", []() -> std::vector<uint8_t> { throw Error("unreadable"); }),
                 Error);
    EXPECT_EQ(*cache.get("d", maker(5)), std::vector<uint8_t>{5});
}

TEST(ResidualStream, AVersionThreeConnectionGetsThePlainSectionAndNoPreview) {
    const ResidualTestCloud& rc = residualCloud();
    MachineDriver d;
    const auto frames = wholeResidualStream(d, 3);
    ASSERT_GE(frames.size(), 2u);
    EXPECT_EQ(frames[0].header.type, FrameType::Coarse);
    EXPECT_EQ(loadLE32(frames[0].payload.data()), kCoarseMagic);
    EXPECT_EQ(frames[0].payload, encodeCoarseSection(rc.header, rc.coarse, CoarseEncoding::Plain));
    EXPECT_EQ(coarseOf(frames[0], rc.header).values, rc.coarse.values);
    for (size_t i = 1; i < frames.size(); ++i) EXPECT_EQ(frames[i].header.type, FrameType::Chunks);
}

TEST(ResidualStream, AResumeHoldsTheCoarseGridAlreadyAndGetsChunksOnly) {
    const ResidualTestCloud& rc = residualCloud();
    MachineDriver d;
    askForResidualCloud(d, kProtocolVersion, residualRequest(firstSampleOfChunk(rc.header, 2)));
    const auto frames = d.frames();
    ASSERT_FALSE(frames.empty());
    EXPECT_EQ(frames[0].header.type, FrameType::Chunks);
    EXPECT_EQ(frames[0].header.firstChunk, 2u);
}

TEST(ResidualStream, AVersionTwoConnectionIsToldToUpgrade) {
    MachineDriver d;
    askForResidualCloud(d, 2);
    const auto e = d.error();
    ASSERT_TRUE(e);
    EXPECT_EQ(e->code, ErrorCode::BadRequest);
    EXPECT_NE(e->message.find("protocol version 3"), std::string::npos) << e->message;
    EXPECT_TRUE(d.frames().empty());

    MachineDriver byParams;
    byParams.greet(2);
    Stream s;
    s.cloud.params = CloudParams{"lumpy", 1000};
    s.cloud.params->residual = 2;
    byParams.send(s);
    const auto p = byParams.error();
    ASSERT_TRUE(p);
    EXPECT_EQ(p->code, ErrorCode::BadMessage);
    EXPECT_NE(p->message.find("cloud fields of protocol version 3"), std::string::npos)
        << p->message;
    EXPECT_TRUE(byParams.clouds->requested.empty());
}

TEST(ResidualStream, ACloudByParametersIsAskedForAndItsFitReportedAsAScan) {
    MachineDriver d;
    d.clouds->statuses = {building("fit", 0.0)};
    d.greet();
    Stream s;
    s.cloud.params = CloudParams{"lumpy", 1000};
    s.cloud.params->residual = 4;
    d.send(s);
    const auto p = d.last<Progress>();
    ASSERT_TRUE(p);
    EXPECT_EQ(p->phase, ProgressPhase::Scan);
    ASSERT_FALSE(d.clouds->requested.empty());
    EXPECT_EQ(d.clouds->requested.front().residual, 4);
}

TEST(ResidualStream, ATargetErrorEndsAtTheResidualsBudget) {
    const ResidualTestCloud& rc = residualCloud();
    // An error whose residual budget falls inside the cloud, and whose
    // plain budget lies past its end.
    const TargetErrorStop stop{2.0, 16, 16, 1.0 / 16};
    const uint64_t budget = sampleBudget(stop, rc.header);
    ASSERT_LT(budget, rc.header.sampleCount / 2);
    ASSERT_GT(sampleBudget(stop), budget);
    MachineDriver d;
    askForResidualCloud(d, kProtocolVersion, residualRequest(0, stop));
    d.streamToTheEnd();
    const uint64_t end = firstSampleOfChunk(rc.header, chunkOfSample(rc.header, budget - 1) + 1);
    d.expectDone(DoneReason::StopRuleMet, end);
}

}  // namespace
}  // namespace mcvr::test
