// What protocol version 3 adds for residual clouds: the cloud parameter
// "residual" in `stream` and in the cloud query, the coarse frame, and the
// target-error budget at the residual's variance; and what version 4 adds:
// the preview frame.

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/image/image_quantization.h"
#include "protocol/cloud_query.h"
#include "protocol/parameter_error.h"
#include "tests/protocol/protocol_fixtures.h"

namespace mcvr::protocol {
namespace {

/// Expects `f` to throw a ProtocolError with `code` whose text holds `text`.
template <class F>
void expectRefused(F&& f, ErrorCode code, const std::string& text) {
    EXPECT_EQ(test::expectProtocolError(f, text), code) << text;
}

const char* kStreamPrefix =
    R"({"type":"stream","first_sample":0,"stop":{"samples":5},"cloud":{"volume":"engine",)"
    R"("samples":1000,"method":"mc","seed":1,)";

Stream parsedStream(const std::string& cloudTail) {
    return std::get<Stream>(parseClientMessage(kStreamPrefix + cloudTail + "}}"));
}

TEST(ResidualProtocol, VersionFourIsSpokenAndTheOlderOnesStill) {
    EXPECT_EQ(kProtocolVersion, 4);
    for (int v : {1, 2, 3, 4}) EXPECT_TRUE(isSupportedVersion(v));
}

TEST(ResidualProtocol, TheStreamsCloudTakesAResidualFactorAndRoundTrips) {
    const Stream s = parsedStream(R"("kernel":"tent","residual":4)");
    ASSERT_TRUE(s.cloud.params);
    EXPECT_EQ(s.cloud.params->residual, 4);
    EXPECT_TRUE(s.cloud.params->needsVersion3());
    EXPECT_EQ(std::get<Stream>(parseClientMessage(serialize(ClientMessage{s}))), s);
    EXPECT_EQ(parsedStream(R"("kernel":"tent")").cloud.params->residual, 0);
}

TEST(ResidualProtocol, AResidualFactorOtherThan248OrWithoutTheTentIsRefused) {
    expectRefused([] { parsedStream(R"("kernel":"tent","residual":3)"); }, ErrorCode::BadMessage,
                  "expected 2, 4 or 8");
    expectRefused([] { parsedStream(R"("kernel":"tent","residual":16)"); }, ErrorCode::BadMessage,
                  "residual");
    expectRefused([] { parsedStream(R"("kernel":"box","residual":2)"); }, ErrorCode::BadMessage,
                  "tent kernel");
    expectRefused([] { parsedStream(R"("kernel":"tent","normals":true,"residual":2)"); },
                  ErrorCode::BadMessage, "no normals");
}

TEST(ResidualProtocol, TheCloudQueryTakesResidualAndItIsPartOfTheIdentity) {
    const CloudParams p = parseCloudQuery({{"residual", "8"}, {"samples", "64K"}}, 1 << 30);
    EXPECT_EQ(p.residual, 8);
    EXPECT_NE(p.canonical().find("&residual=8&"), std::string::npos) << p.canonical();
    EXPECT_EQ(parseCloudQuery({{"samples", "64K"}}, 1 << 30).canonical().find("residual"),
              std::string::npos);
    EXPECT_THROW(parseCloudQuery({{"residual", "3"}}, 1 << 30), ParameterError);
    EXPECT_THROW(parseCloudQuery({{"residual", "Auto"}}, 1 << 30), ParameterError);
    EXPECT_THROW(parseCloudQuery({{"residual", "2"}, {"kernel", "box"}}, 1 << 30), ParameterError);
    EXPECT_THROW(parseCloudQuery({{"residual", "2"}, {"normals", "1"}}, 1 << 30), ParameterError);
}

TEST(ResidualProtocol, AutoLeavesTheFactorToTheServerInTheQueryAndTheStream) {
    const CloudParams p = parseCloudQuery({{"residual", "auto"}}, 1 << 30);
    EXPECT_EQ(p.residual, CloudParams::kAutoResidual);
    EXPECT_TRUE(p.needsVersion3());
    EXPECT_NE(p.canonical().find("&residual=auto&"), std::string::npos) << p.canonical();
    EXPECT_THROW(parseCloudQuery({{"residual", "auto"}, {"kernel", "box"}}, 1 << 30),
                 ParameterError);
    const Stream s = parsedStream(R"("kernel":"tent","residual":"auto")");
    EXPECT_EQ(s.cloud.params->residual, CloudParams::kAutoResidual);
    const std::string wire = serialize(ClientMessage{s});
    EXPECT_NE(wire.find(R"("residual":"auto")"), std::string::npos) << wire;
    EXPECT_EQ(std::get<Stream>(parseClientMessage(wire)), s);
    expectRefused([] { parsedStream(R"("kernel":"tent","residual":"four")"); },
                  ErrorCode::BadMessage, "\"auto\"");
    expectRefused([] { parsedStream(R"("kernel":"tent","residual":-1)"); }, ErrorCode::BadMessage,
                  "residual");
    EXPECT_EQ(parseResidual("4", "--residual"), 4);
    EXPECT_EQ(residualText(CloudParams::kAutoResidual), "auto");
    EXPECT_THROW(parseResidual("3", "--residual"), ArgumentError);
}

CloudHeader residualHeader() {
    CloudHeader h;
    h.formatVersion = 3;
    h.sampleCount = 1000;
    h.chunkSamples = 1000;
    h.residual = ResidualFields{2, "tent", 100.0, 15.0, 5.0};
    return h;
}

FrameHeader coarseFrameHeader(const CloudHeader& cloud) {
    FrameHeader f;
    f.type = FrameType::Coarse;
    f.cloud = CloudId::fromHex(cloud.contentHash());
    f.sequence = 0;
    f.layout = ChunkLayout::of(cloud);
    return f;
}

TEST(ResidualProtocol, ACoarseFrameRoundTripsAndYieldsItsSection) {
    const CloudHeader cloud = residualHeader();
    const std::vector<uint8_t> section(40, 7);
    const std::vector<uint8_t> bytes = encodeFrame(coarseFrameHeader(cloud), section);
    const FrameView view = decodeFrame(bytes);
    EXPECT_EQ(view.header, coarseFrameHeader(cloud));
    const auto got = coarseSection(cloud, view);
    EXPECT_EQ(std::vector<uint8_t>(got.begin(), got.end()), section);
    expectRefused([&] { frameChunks(cloud, view); }, ErrorCode::BadMessage,
                  "a coarse frame where chunks were expected");
}

TEST(ResidualProtocol, ACoarseFrameWithCountsOrForAnotherCloudIsRefused) {
    const CloudHeader cloud = residualHeader();
    const std::vector<uint8_t> section(40, 7);
    FrameHeader counted = coarseFrameHeader(cloud);
    counted.sampleCount = 1;
    expectRefused([&] { decodeFrame(encodeFrame(counted, section)); }, ErrorCode::BadMessage,
                  "expected all 0");
    expectRefused(
        [&] { decodeFrame(encodeFrame(coarseFrameHeader(cloud), std::vector<uint8_t>(11))); },
        ErrorCode::BadMessage, "too short for a coarse section");
    const std::vector<uint8_t> bytes = encodeFrame(coarseFrameHeader(cloud), section);
    const FrameView view = decodeFrame(bytes);
    CloudHeader plain = cloud;
    plain.residual.reset();
    expectRefused([&] { coarseSection(plain, view); }, ErrorCode::BadMessage, "plain cloud");
    CloudHeader other = cloud;
    other.seed = 99;
    expectRefused([&] { coarseSection(other, view); }, ErrorCode::BadMessage, "cloud id");
}

FrameHeader previewFrameHeader(const CloudHeader& cloud) {
    FrameHeader f = coarseFrameHeader(cloud);
    f.type = FrameType::Preview;
    return f;
}

TEST(ResidualProtocol, APreviewFrameRoundTripsAndYieldsItsSection) {
    const CloudHeader cloud = residualHeader();
    const std::vector<uint8_t> section(40, 5);
    const std::vector<uint8_t> bytes = encodeFrame(previewFrameHeader(cloud), section);
    const FrameView view = decodeFrame(bytes);
    EXPECT_EQ(view.header, previewFrameHeader(cloud));
    const auto got = previewSection(cloud, view);
    EXPECT_EQ(std::vector<uint8_t>(got.begin(), got.end()), section);
    expectRefused([&] { frameChunks(cloud, view); }, ErrorCode::BadMessage,
                  "a preview frame where chunks were expected");
    expectRefused([&] { coarseSection(cloud, view); }, ErrorCode::BadMessage,
                  "a preview frame where the coarse frame of a residual cloud was expected");
    const std::vector<uint8_t> coarse = encodeFrame(coarseFrameHeader(cloud), section);
    expectRefused([&] { previewSection(cloud, decodeFrame(coarse)); }, ErrorCode::BadMessage,
                  "a coarse frame where the preview frame of a residual cloud was expected");
}

TEST(ResidualProtocol, APreviewFrameWithCountsOrForAnotherCloudIsRefused) {
    const CloudHeader cloud = residualHeader();
    const std::vector<uint8_t> section(40, 5);
    FrameHeader counted = previewFrameHeader(cloud);
    counted.firstChunk = 2;
    expectRefused([&] { decodeFrame(encodeFrame(counted, section)); }, ErrorCode::BadMessage,
                  "a preview frame with sample or chunk fields set");
    expectRefused(
        [&] { decodeFrame(encodeFrame(previewFrameHeader(cloud), std::vector<uint8_t>(15))); },
        ErrorCode::BadMessage, "too short for a preview section of at least 16");
    const std::vector<uint8_t> bytes = encodeFrame(previewFrameHeader(cloud), section);
    const FrameView view = decodeFrame(bytes);
    CloudHeader plain = cloud;
    plain.residual.reset();
    expectRefused([&] { previewSection(plain, view); }, ErrorCode::BadMessage, "plain cloud");
    CloudHeader other = cloud;
    other.seed = 99;
    expectRefused([&] { previewSection(other, view); }, ErrorCode::BadMessage, "cloud id");
    FrameHeader newer = previewFrameHeader(cloud);
    newer.type = FrameType(4);
    expectRefused([&] { decodeFrame(encodeFrame(newer, section)); }, ErrorCode::BadMessage,
                  "unknown frame type 4");
}

TEST(ResidualProtocol, ATargetErrorTakesTheResidualsShareOfTheSamples) {
    const TargetErrorStop stop{2.0, 512, 512, 1.0 / 16};
    const double share = 20.0 / 100.0;
    const double oneLevel = double(samplesForOneGrayLevel({512, 512}, 1.0 / 16));
    EXPECT_EQ(sampleBudget(stop, residualHeader()),
              uint64_t(std::ceil(oneLevel * share * share / 4.0)));
    CloudHeader plain = residualHeader();
    plain.residual.reset();
    EXPECT_EQ(sampleBudget(stop, plain), sampleBudget(stop));
    EXPECT_EQ(sampleBudget(SampleCountStop{77}, residualHeader()), 77u);
}

}  // namespace
}  // namespace mcvr::protocol
