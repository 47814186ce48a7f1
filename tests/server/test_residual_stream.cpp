// A residual cloud's stream (protocol version 3): the coarse frame first,
// counted like every frame, then the chunks; a resume without it; older
// connections told to upgrade; a cloud by parameters whose fit is a scan;
// a target error met at the residual's budget.

#include <gtest/gtest.h>

#include <sstream>

#include "core/cloud/chunk_schedule.h"
#include "core/cloud/coarse_section.h"
#include "core/sampling/residual_preprocess.h"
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

void offerResidualCloud(MachineDriver& d) {
    d.clouds->files[residualCloud().hash] = residualCloud().path;
}

TEST(ResidualStream, TheCoarseFrameComesFirstThenEveryChunk) {
    const ResidualTestCloud& rc = residualCloud();
    MachineDriver d;
    offerResidualCloud(d);
    d.greet();
    d.send(residualRequest());
    d.streamToTheEnd();
    d.expectDone(DoneReason::EndOfCloud, rc.header.sampleCount);
    const auto frames = d.frames();
    ASSERT_GE(frames.size(), 2u);
    EXPECT_EQ(frames[0].header.type, FrameType::Coarse);
    EXPECT_EQ(frames[0].header.sequence, 0u);
    const FrameView view{frames[0].header, frames[0].payload};
    const auto section = coarseSection(rc.header, view);
    std::istringstream in(std::string(section.begin(), section.end()));
    EXPECT_EQ(readCoarseSection(in, rc.header, "the coarse frame").values, rc.coarse.values);
    uint64_t chunk = 0, sample = 0, bytes = 0;
    for (size_t i = 0; i < frames.size(); ++i) {
        const auto& f = frames[i];
        bytes += kFrameHeaderBytes + f.payload.size();
        EXPECT_EQ(f.header.sequence, i);
        if (i == 0) continue;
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

TEST(ResidualStream, AResumeHoldsTheCoarseGridAlreadyAndGetsChunksOnly) {
    const ResidualTestCloud& rc = residualCloud();
    MachineDriver d;
    offerResidualCloud(d);
    d.greet();
    d.send(residualRequest(firstSampleOfChunk(rc.header, 2)));
    const auto frames = d.frames();
    ASSERT_FALSE(frames.empty());
    EXPECT_EQ(frames[0].header.type, FrameType::Chunks);
    EXPECT_EQ(frames[0].header.firstChunk, 2u);
}

TEST(ResidualStream, AVersionTwoConnectionIsToldToUpgrade) {
    MachineDriver d;
    offerResidualCloud(d);
    d.greet(2);
    d.send(residualRequest());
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
    offerResidualCloud(d);
    d.greet();
    d.send(residualRequest(0, stop));
    d.streamToTheEnd();
    const uint64_t end = firstSampleOfChunk(rc.header, chunkOfSample(rc.header, budget - 1) + 1);
    d.expectDone(DoneReason::StopRuleMet, end);
}

}  // namespace
}  // namespace mcvr::test
