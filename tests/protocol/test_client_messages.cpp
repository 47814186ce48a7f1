// Client messages: every one round-trips, and every way of breaking one is
// refused with an error that names the field.

#include <gtest/gtest.h>

#include "core/cloud/residual_fields.h"

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/cloud/residual_fields.h"
#include "core/image/image_quantization.h"
#include "tests/protocol/protocol_fixtures.h"

namespace mcvr::protocol {
namespace {

using json = nlohmann::json;
using test::expectProtocolError;

TEST(ClientMessages, EachTypeHasItsWireName) {
    std::vector<std::string> names;
    for (const ClientMessage& m : test::everyClientMessage()) {
        const std::string name(messageType(m));
        if (names.empty() || names.back() != name) names.push_back(name);
    }
    EXPECT_EQ(names, (std::vector<std::string>{"hello", "stream", "ack", "pause", "resume",
                                               "set_stop", "stop"}));
}

TEST(ClientMessages, EveryMessageRoundTrips) {
    for (const ClientMessage& m : test::everyClientMessage())
        test::expectRoundTrip(m, parseClientMessage,
                              [&m](const ClientMessage& back) { EXPECT_EQ(back, m); });
}

TEST(ClientMessages, StreamDefaultsItsOptionalFields) {
    const auto s = std::get<Stream>(
        parseClientMessage(R"({"type":"stream","cloud":{"id":"0123456789abcdef0123456789abcdef"},)"
                           R"("first_sample":0,"stop":{"samples":5}})"));
    EXPECT_EQ(s.targetIntervalMs, kDefaultTargetIntervalMs);
    EXPECT_EQ(s.maxFrameBytes, kDefaultFramePayloadBytes);
    EXPECT_EQ(s.stop, StopRule(SampleCountStop{5}));
    EXPECT_FALSE(s.cloud.params.has_value());
}

TEST(ClientMessages, StandaloneFromJsonIsAsStrict) {
    EXPECT_THROW(json::parse(R"({"type":"ack","sequence":1,"samples":2})").get<Ack>(),
                 ProtocolError);
    EXPECT_THROW(json::parse(R"({"type":"stop"})").get<Pause>(), ProtocolError);
    EXPECT_EQ(json::parse(R"({"samples":3})").get<StopRule>(), StopRule(SampleCountStop{3}));
    EXPECT_THROW(json::parse(R"({"samples":3,"width":1})").get<StopRule>(), ProtocolError);
}

// A valid stream message with one field replaced (or removed, for null).
std::string streamWith(const std::string& pointer, const json& value) {
    return test::withField(serialize(test::everyClientMessage()[1]), pointer, value);
}

using test::BadMessage;

std::vector<BadMessage> badMessages() {
    const std::string hello = R"({"type":"hello","magic":"mcvr-stream","protocol":1,)";
    const std::string deep = std::string(40, '[') + std::string(40, ']');
    return {
        // Not a message at all.
        {"", "client message is not valid JSON"},
        {"{\"type\":", "client message is not valid JSON"},
        {"[1,2]", "client message: expected a JSON object, found [1,2]"},
        {R"({"protocol":1})", "client message: required field \"type\" is missing"},
        {R"({"type":7})", "client message: field \"type\" is 7; expected a message type name"},
        {R"({"type":"subscribe"})",
         "unknown message type \"subscribe\"; protocol 1..4 knows hello, "
         "stream, ack, pause, resume, set_stop, stop"},
        {R"({"type":"welcome"})", "unknown message type \"welcome\""},
        {R"({"type":"pause","x":)" + deep + "}", "nests arrays and objects deeper than 32"},
        // hello
        {hello + R"("client":"c","x":1})", "hello message: unknown field \"x\""},
        {hello + R"("client":5})", "hello message: field \"client\" is 5; expected a string"},
        {hello + "\"client\":\"tab\\there\"}",
         "field \"client\" is \"tab\\there\"; expected a "
         "name of printable ASCII"},
        {R"({"type":"hello","magic":"mcvr-stream","protocol":1})",
         "hello message: required field \"client\" is missing"},
        {R"({"type":"hello","magic":"mcvr-stream","protocol":"1","client":"c"})",
         "field \"protocol\" is \"1\"; expected an integer in [0, 65535]"},
        {R"({"type":"hello","magic":"mcvr-stream","protocol":-1,"client":"c"})",
         "field \"protocol\" is -1"},
        // stream: the cloud
        {streamWith("/cloud", json::object()),
         "stream message: the cloud is named neither by "
         "\"id\""},
        {streamWith("/cloud", 5), "stream message: field \"cloud\" is 5; expected a JSON object"},
        {streamWith("/cloud/samples", -5),
         "stream message: field \"cloud.samples\" is -5; expected an integer in [1, "},
        {streamWith("/cloud/samples", 0), "field \"cloud.samples\" is 0"},
        {streamWith("/cloud/samples", 1.5), "field \"cloud.samples\" is 1.5"},
        {streamWith("/cloud/samples", (uint64_t(1) << 48) + 1), "field \"cloud.samples\" is "},
        {streamWith("/cloud/method", "mcx"),
         "field \"cloud.method\" is \"mcx\"; expected \"mc\", \"qmc\" or \"hybrid\""},
        {streamWith("/cloud/kernel", "cubic"), "field \"cloud.kernel\" is \"cubic\""},
        {streamWith("/cloud/kernel", "trilinear"), "field \"cloud.kernel\" is \"trilinear\""},
        {streamWith("/cloud/seed", -1), "field \"cloud.seed\" is -1"},
        {streamWith("/cloud/volume", "../etc/passwd"),
         "field \"cloud.volume\" is "
         "\"../etc/passwd\"; expected a volume name"},
        {streamWith("/cloud/volume", ".hidden"), "field \"cloud.volume\" is \".hidden\""},
        {streamWith("/cloud/volume", ""), "field \"cloud.volume\" is \"\""},
        {streamWith("/cloud/volume", "a\\b"), "field \"cloud.volume\""},
        {streamWith("/cloud/volume", "a\nb"), "field \"cloud.volume\""},
        {streamWith("/cloud/volume", std::string(256, 'v')), "field \"cloud.volume\""},
        {streamWith("/cloud/volume", nullptr), "required field \"cloud.volume\" is missing"},
        {streamWith("/cloud/id", "0123456789ABCDEF0123456789ABCDEF"),
         "field \"cloud.id\" is \"0123456789ABCDEF0123456789ABCDEF\"; expected 32 lower-case"},
        {streamWith("/cloud/id", "0123"), "field \"cloud.id\" is \"0123\""},
        {streamWith("/cloud/colour", "red"), "unknown field \"cloud.colour\""},
        {streamWith("/cloud/normals", 1), "field \"cloud.normals\" is 1; expected true or false"},
        {streamWith("/cloud/image", 512), "field \"cloud.image\" is 512; expected a JSON object"},
        {streamWith("/cloud/image", {{"width", 512}}),
         "required field \"cloud.image.height\" is missing"},
        {streamWith("/cloud/image", {{"width", 0}, {"height", 5}}),
         "field \"cloud.image.width\" is 0; expected an integer in [1, 16384]"},
        {streamWith("/cloud/image", {{"width", 5}, {"height", 5}, {"max_zoom", 0.5}}),
         "field \"cloud.image.max_zoom\" is 0.5"},
        {streamWith("/cloud/image", {{"width", 5}, {"height", 5}, {"depth", 5}}),
         "unknown field \"cloud.image.depth\""},
        // stream: the other fields
        {streamWith("/first_sample", -1),
         "stream message: field \"first_sample\" is -1; expected an integer in [0, "},
        {streamWith("/first_sample", nullptr), "required field \"first_sample\" is missing"},
        {streamWith("/target_interval_ms", 9.99),
         "field \"target_interval_ms\" is 9.99; expected a number in [10, 60000]"},
        {streamWith("/target_interval_ms", 60001), "field \"target_interval_ms\" is 60001"},
        {streamWith("/target_interval_ms", "fast"), "field \"target_interval_ms\" is \"fast\""},
        {streamWith("/max_frame_bytes", 100), "field \"max_frame_bytes\" is 100"},
        {streamWith("/max_frame_bytes", uint64_t(1) << 31), "field \"max_frame_bytes\" is "},
        {streamWith("/stop", nullptr), "required field \"stop\" is missing"},
        {streamWith("/stop", json::object()), "a stopping rule is either"},
        {streamWith("/stop", {{"samples", 1}, {"target_error", 1}}), "a stopping rule is either"},
        {streamWith("/stop", {{"samples", -3}}), "field \"stop.samples\" is -3"},
        {streamWith("/stop", {{"samples", 1}, {"width", 5}}), "unknown field \"stop.width\""},
        {streamWith("/stop", {{"target_error", 1}, {"width", 512}, {"height", 512}}),
         "required field \"stop.brightness\" is missing"},
        {streamWith("/stop",
                    {{"target_error", 0}, {"width", 512}, {"height", 512}, {"brightness", 1}}),
         "field \"stop.target_error\" is 0; expected a number in [0.001, 256]"},
        {streamWith("/stop",
                    {{"target_error", 1}, {"width", 0}, {"height", 512}, {"brightness", 1}}),
         "field \"stop.width\" is 0; expected an integer in [1, 16384]"},
        {streamWith("/stop",
                    {{"target_error", 1}, {"width", 5}, {"height", 16385}, {"brightness", 1}}),
         "field \"stop.height\" is 16385"},
        {streamWith("/stop",
                    {{"target_error", 1}, {"width", 5}, {"height", 5}, {"brightness", 257}}),
         "field \"stop.brightness\" is 257"},
        {streamWith("/stop",
                    {{"target_error", 1}, {"width", 5}, {"height", 5}, {"brightness", -1}}),
         "field \"stop.brightness\" is -1"},
        {streamWith("/priority", 1), "stream message: unknown field \"priority\""},
        // ack and the empty messages
        {R"({"type":"ack","sequence":1,"samples":2})", "required field \"bytes\" is missing"},
        {R"({"type":"ack","sequence":1.5,"samples":2,"bytes":3})",
         "ack message: field \"sequence\" is 1.5"},
        {R"({"type":"ack","sequence":1,"samples":-2,"bytes":3})", "field \"samples\" is -2"},
        {R"({"type":"ack","sequence":1,"samples":2,"bytes":true})", "field \"bytes\" is true"},
        {R"({"type":"pause","now":true})", "pause message: unknown field \"now\""},
        {R"({"type":"resume","x":null})", "resume message: unknown field \"x\""},
        {R"({"type":"stop","reason":"bored"})", "stop message: unknown field \"reason\""},
        {R"({"type":"set_stop"})", "set_stop message: required field \"stop\" is missing"},
        {R"({"type":"set_stop","stop":{"samples":0}})", "field \"stop.samples\" is 0"},
    };
}

TEST(ClientMessages, EveryBrokenMessageIsRefusedNamingWhatIsWrong) {
    for (const BadMessage& bad : badMessages()) {
        SCOPED_TRACE(bad.text.substr(0, 200));
        const ErrorCode code =
            expectProtocolError([&] { parseClientMessage(bad.text); }, bad.expected);
        EXPECT_EQ(code, ErrorCode::BadMessage);
    }
}

TEST(ClientMessages, ErrorTextsAreAsciiEvenForBinaryInput) {
    const std::string text = std::string(R"({"type":"hello","magic":"mcvr-stream","protocol":1,)") +
                             "\"client\":\"\xc3\xa9\xe2\x82\xac\"}";
    try {
        parseClientMessage(text);
        FAIL() << "accepted a non-ASCII client name";
    } catch (const ProtocolError& e) {
        for (char c : std::string(e.what())) EXPECT_TRUE(c >= 0x20 && c < 0x7f) << e.what();
    }
}

TEST(ClientMessages, OversizedMessagesAndFieldsAreLimitErrors) {
    const std::string big =
        R"({"type":"pause","pad":")" + std::string(kMaxClientMessageBytes, 'x') + "\"}";
    EXPECT_EQ(
        expectProtocolError([&] { parseClientMessage(big); }, "exceeds the limit of 65536 bytes"),
        ErrorCode::LimitExceeded);
    const std::string longName =
        R"({"type":"hello","magic":"mcvr-stream","protocol":1,"client":")" +
        std::string(kMaxPeerNameBytes + 1, 'n') + "\"}";
    EXPECT_EQ(expectProtocolError([&] { parseClientMessage(longName); },
                                  "field \"client\" holds 129 bytes; the limit is 128"),
              ErrorCode::LimitExceeded);
}

TEST(ClientMessages, VolumeNamesStayInsideTheDataFolder) {
    for (const char* ok : {"engine", "CT head", "a.b", "x_1-2", "\xc3\xa9t\xc3\xa9"})
        EXPECT_TRUE(isValidVolumeName(ok)) << ok;
    for (const char* bad : {"", ".", "..", "../x", "a/b", "a\\b", ".env", "a\x01"})
        EXPECT_FALSE(isValidVolumeName(bad)) << bad;
    EXPECT_TRUE(isValidVolumeName(std::string(kMaxVolumeNameBytes, 'v')));
    EXPECT_FALSE(isValidVolumeName(std::string(kMaxVolumeNameBytes + 1, 'v')));
}

TEST(StopRules, SampleCountIsItsOwnBudget) {
    EXPECT_EQ(sampleBudget(SampleCountStop{12345}), 12345u);
    EXPECT_EQ(sampleBudget(SampleCountStop{UINT64_MAX}), kMaxSamples);
}

TEST(StopRules, TargetErrorScalesTheEq17Budget) {
    const ImageSize size{512, 384};
    const uint64_t oneLevel = samplesForOneGrayLevel(size, 1.0 / 16.0);
    EXPECT_EQ(sampleBudget(TargetErrorStop{1.0, 512, 384, 1.0 / 16.0}), oneLevel);
    // Half the error takes four times the samples, twice the error a quarter.
    EXPECT_EQ(sampleBudget(TargetErrorStop{0.5, 512, 384, 1.0 / 16.0}), 4 * oneLevel);
    EXPECT_EQ(sampleBudget(TargetErrorStop{2.0, 512, 384, 1.0 / 16.0}), (oneLevel + 3) / 4);
    // The extreme rule a message may carry stays within the sample cap.
    EXPECT_EQ(sampleBudget(TargetErrorStop{kMinTargetErrorGray, kMaxImageSide, kMaxImageSide,
                                           kMaxBrightness}),
              kMaxSamples);
}

// A residual cloud's image has no error estimate, and is biased, until a
// chunk of each sign is in: a target error never stops a stream before.
TEST(StopRules, AResidualTargetWaitsForBothSigns) {
    CloudHeader h;
    h.formatVersion = 3;
    h.sampleCount = uint64_t(1) << 20;
    h.chunkSamples = 4096;
    h.residual = ResidualFields{2, "tent", 1000.0, 5.0, 5.0};  // D/F = 0.01
    const TargetErrorStop target{2.0, 32, 32, 1.0 / 16.0};
    const uint64_t scaled = (sampleBudget(target) + 9999) / 10000;
    ASSERT_LT(scaled, 4096u);
    EXPECT_EQ(samplesForBothSigns(h), 4097u);
    EXPECT_EQ(sampleBudget(target, h), 4097u);
    EXPECT_EQ(sampleBudget(SampleCountStop{100}, h), 100u);  // a count is what it says
    h.residual->negativeMass = 0.0;  // one sign holds it all: nothing to wait for
    EXPECT_LE(sampleBudget(target, h), scaled + 1);
}

}  // namespace
}  // namespace mcvr::protocol
