#pragma once
// Valid messages of every type and valid frames of small clouds, shared by
// the protocol tests: the round-trip, validation and mutation tests all
// start from these.

#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/cloud/chunk_codec.h"
#include "core/cloud/chunk_schedule.h"
#include "protocol/protocol.h"
#include "tests/core/cloud/cloud_fixtures.h"

namespace mcvr::protocol::test {

/// One or more messages of every client message type and form.
inline std::vector<ClientMessage> everyClientMessage() {
    const CloudId id = CloudId::fromHex("0123456789abcdef00112233445566ff");
    const CloudParams params{"engine", 1u << 20, SamplingMethod::QuasiMonteCarlo,
                             KernelType::BSpline, 42};
    Stream byParams{{std::nullopt, params}, 0, 250.0, SampleCountStop{1000}, 1u << 20};
    Stream byId{{id, std::nullopt},
                65536,
                10.0,
                TargetErrorStop{0.5, 512, 256, 1.0 / 16.0},
                kMaxFramePayloadBytes};
    CloudParams version2 = params;  // with the fields version 2 added
    version2.normals = true;
    version2.image = ImageTarget{640, 480, 2.5};
    Stream byBoth{
        {id, version2}, 1u << 30, 60000.0, SampleCountStop{kMaxSamples}, kMinFramePayloadBytes};
    CloudParams version3 = params;  // with the field version 3 added
    version3.density = parseWindow("bone", "window");
    version3.density.rescale = {1.0, -1024.0};
    Stream mapped{{std::nullopt, version3}, 0, 250.0, SampleCountStop{1000}, 1u << 20};
    return {Hello{kProtocolVersion, "mcvr-client/0.1.0"},
            byParams,
            byId,
            byBoth,
            mapped,
            Ack{0, 65536, 393284},
            Ack{UINT64_MAX, kMaxSamples, UINT64_MAX},
            Pause{},
            Resume{},
            SetStop{SampleCountStop{1}},
            SetStop{TargetErrorStop{2.0, 1, kMaxImageSide, 256.0}},
            Stop{}};
}

/// A cloud description whose header is a valid one of `samples` samples.
inline CloudDescription makeDescription(uint64_t samples = 95, uint32_t chunkSamples = 10) {
    CloudDescription d;
    d.header = mcvr::test::makeHeader(samples, chunkSamples);
    d.firstSample = 20;
    d.endSample = samples;
    return d;
}

/// One or more messages of every server message type.
inline std::vector<ServerMessage> everyServerMessage() {
    ServerLimits limits;
    limits.maxFrameBytes = 1u << 22;
    limits.maxUnackedFrames = 3;
    limits.minIntervalMs = 20;
    limits.maxIntervalMs = 2000;
    limits.idleTimeoutS = 12.5;
    std::vector<ServerMessage> all = {Welcome{kProtocolVersion, "mcvr-server/0.1.0", limits},
                                      VersionMismatch::forClient(7),
                                      makeDescription(),
                                      Progress{ProgressPhase::Scan, 0.25},
                                      Progress{ProgressPhase::Write, 1.0},
                                      Done{DoneReason::StopRuleMet, 65536},
                                      Done{DoneReason::EndOfCloud, 95},
                                      Done{DoneReason::Stopped, 0}};
    for (ErrorCode code :
         {ErrorCode::BadMessage, ErrorCode::BadRequest, ErrorCode::NotFound,
          ErrorCode::LimitExceeded, ErrorCode::Busy, ErrorCode::Timeout,
          ErrorCode::PreprocessFailed, ErrorCode::ShuttingDown, ErrorCode::Internal})
        all.emplace_back(std::in_place_type<ErrorMessage>, code, "what went wrong, and what to do");
    return all;
}

/// A cloud, and a frame of its chunks [firstChunk, firstChunk + chunks)
/// built as a server builds one: from the chunks' bytes as they are.
struct FrameFixture {
    PointCloud cloud;
    FrameHeader header;
    std::vector<uint8_t> payload;
    std::vector<uint8_t> frame;
};

inline FrameFixture makeFrame(uint64_t samples = 95, uint32_t chunkSamples = 10,
                              uint64_t firstChunk = 2, uint32_t chunks = 3,
                              PositionEncoding encoding = PositionEncoding::UNorm16,
                              std::vector<std::string> attributes = {}) {
    FrameFixture f{
        mcvr::test::makeCloud(samples, chunkSamples, encoding, std::move(attributes)), {}, {}, {}};
    const CloudHeader& h = f.cloud.header();
    f.header.cloud = CloudId::fromHex(h.contentHash());
    f.header.sequence = 5;
    f.header.firstChunk = firstChunk;
    f.header.firstSample = firstSampleOfChunk(h, firstChunk);
    f.header.chunkCount = chunks;
    f.header.layout = ChunkLayout::of(h);
    for (uint64_t c = firstChunk; c < firstChunk + chunks; ++c) {
        const uint32_t n = chunkSampleCount(h, c);
        const auto bytes = encodeChunk(h, f.cloud, firstSampleOfChunk(h, c), n);
        f.payload.insert(f.payload.end(), bytes.begin(), bytes.end());
        f.header.sampleCount += n;
    }
    f.frame = encodeFrame(f.header, f.payload);
    return f;
}

/// A bad message and part of the error it must get.
struct BadMessage {
    std::string text;
    std::string expected;
};

/// The JSON text of a message with the field at `pointer` replaced by
/// `value`, or removed when `value` is null.
inline std::string withField(const std::string& message, const std::string& pointer,
                             const nlohmann::json& value) {
    nlohmann::json j = nlohmann::json::parse(message);
    const nlohmann::json::json_pointer at(pointer);
    if (value.is_null())
        j[at.parent_pointer()].erase(at.back());
    else
        j[at] = value;
    return j.dump();
}

/// Serializes `m` and parses it back with `parse`: the text names the
/// message's type, reads back to the same text, and `same(back)` holds.
template <typename Message, typename Parse, typename Same>
void expectRoundTrip(const Message& m, Parse parse, Same same) {
    const std::string text = serialize(m);
    SCOPED_TRACE(text.substr(0, 300));
    const Message back = parse(text);
    ASSERT_EQ(back.index(), m.index());
    EXPECT_EQ(messageType(back), nlohmann::json::parse(text)["type"].template get<std::string>());
    EXPECT_EQ(serialize(back), text);
    same(back);
}

/// Runs `f`, which must throw a ProtocolError whose message contains
/// `expected`; returns the error's code.
template <typename F>
ErrorCode expectProtocolError(F&& f, const std::string& expected) {
    try {
        f();
    } catch (const ProtocolError& e) {
        EXPECT_NE(std::string(e.what()).find(expected), std::string::npos)
            << "message: " << e.what() << "\nexpected to contain: " << expected;
        return e.code();
    }
    ADD_FAILURE() << "no ProtocolError; expected one containing: " << expected;
    return ErrorCode::Internal;
}

}  // namespace mcvr::protocol::test
